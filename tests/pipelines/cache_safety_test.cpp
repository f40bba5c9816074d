// A shared cache stays whole (issue 24, item 6).
//   (a) `explica gc` and the runs that store into the same cache exclude each other (CACHE/lock):
//       before, gc took no lock on the cache and could remove an object a run of another output
//       folder had just stored and not yet named in its manifest or history.
//   (b) An output is a hard link to its cache object; every explica writer replaces a file
//       (temporary + rename), so an output path that explica writes again leaves the object
//       intact, and the objects are read-only.  Before, `explica plan -o` and the reports wrote
//       in place, and as root (who ignores the read-only mode) truncated the object too.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>

#include "pipelines/versioning/file_hash.hpp"
#include "pipelines/versioning/folder_lock.hpp"
#include "pipelines/versioning/object_store.hpp"
#include "tests/child_process.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;
namespace vs = pipelines::versioning;
using test::run_explica;

const std::string kSmall =
    " --set train_problems.count=12 --set test_problems.count=4 --set test_problems.max_hidden=3";

class CacheSafety : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch_{"explica-cache-safety"};
  const fs::path cache_ = scratch_.path() / "cache";
  std::string args(const fs::path& out) const {
    return "quickstart --out " + out.string() + " --cache " + cache_.string() + kSmall;
  }
  std::string gc_args(const fs::path& out) const {
    return "quickstart --out " + out.string() + " --cache " + cache_.string();
  }
  // step id -> the file hash the manifest records for its output.
  std::map<std::string, std::string> file_hashes(const fs::path& out) const {
    std::ifstream in(out / "manifest.json");
    const auto j = nlohmann::json::parse(in);
    std::map<std::string, std::string> hashes;
    for (const auto& [id, e] : j.at("steps").items()) hashes[id] = e.at("file_hash").get<std::string>();
    return hashes;
  }
  // An object a run elsewhere has just stored and not yet named anywhere.
  std::string store_fresh_object() const {
    const fs::path file = scratch_.path() / "fresh.bin";
    std::ofstream(file) << "made by a run of another output folder, not yet in its manifest";
    const std::string hash = vs::file_hash(file);
    vs::ObjectStore(cache_).put(file, hash);
    return hash;
  }
};

TEST_F(CacheSafety, GcDoesNotRemoveAnObjectARunElsewhereIsStoring) {
  ASSERT_EQ(run_explica("run " + args(scratch_.path() / "A")).exit_code, 0);
  std::string fresh;
  {
    // What the runner holds from before its first store until its history names what it stored.
    const vs::CacheLock storing(cache_, vs::CacheLock::Mode::Shared, true, "explica run elsewhere");
    fresh = store_fresh_object();
    const auto gc = run_explica("gc " + gc_args(scratch_.path() / "A"));
    EXPECT_EQ(gc.exit_code, 2) << gc.output;
    EXPECT_NE(gc.output.find("cache " + cache_.string() + " is in use"), std::string::npos) << gc.output;
    EXPECT_TRUE(vs::ObjectStore(cache_).verify(fresh)) << "gc removed an object a running run had just stored";

    // With --wait, gc waits for the run and removes nothing meanwhile.
    test::ChildProcess waiting({EXPLICA_BINARY, "gc", "quickstart", "--out", (scratch_.path() / "A").string(),
                                "--cache", cache_.string(), "--wait"},
                               scratch_.path() / "gc-wait");
    ASSERT_TRUE(waiting.wait_for_stderr("waiting for", std::chrono::seconds(20))) << waiting.errors();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_TRUE(vs::ObjectStore(cache_).verify(fresh));
    // Still waiting (then stopped: the run ends here without naming `fresh`, and gc may take it).
    EXPECT_EQ(waiting.wait(std::chrono::seconds(0)), -1000) << "gc --wait did not wait: " << waiting.errors();
  }
  const auto gc = run_explica("gc " + gc_args(scratch_.path() / "A"));
  EXPECT_EQ(gc.exit_code, 0) << gc.output;
  EXPECT_FALSE(vs::ObjectStore(cache_).contains(fresh));
  // The folder's own outputs are all kept.
  for (const auto& [id, hash] : file_hashes(scratch_.path() / "A"))
    EXPECT_TRUE(vs::ObjectStore(cache_).verify(hash)) << id;
}

TEST_F(CacheSafety, ARunWaitsWhileGcHoldsTheCache) {
  std::optional<vs::CacheLock> gc;
  gc.emplace(cache_, vs::CacheLock::Mode::Exclusive, false, "explica gc elsewhere");
  test::ChildProcess run({EXPLICA_BINARY, "run", "quickstart", "--out", (scratch_.path() / "B").string(), "--cache",
                          cache_.string(), "--set", "train_problems.count=12", "--set", "test_problems.count=4", "--set",
                          "test_problems.max_hidden=3"},
                         scratch_.path() / "run-b");
  ASSERT_TRUE(run.wait_for_stderr("waiting for PID", std::chrono::seconds(20))) << run.errors();
  EXPECT_NE(run.errors().find("explica gc elsewhere"), std::string::npos) << run.errors();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(fs::exists(scratch_.path() / "B" / "train_problems.rec")) << "the run stored while gc held the cache";
  gc.reset();
  EXPECT_EQ(run.wait(std::chrono::seconds(60)), 0) << run.errors();
}

TEST_F(CacheSafety, AnOutputPathExplicaWritesAgainLeavesItsCacheObjectIntact) {
  const fs::path out = scratch_.path() / "C";
  ASSERT_EQ(run_explica("run " + args(out)).exit_code, 0);
  const auto hashes = file_hashes(out);
  const vs::ObjectStore store(cache_);
  const auto same_inode = [](const fs::path& a, const fs::path& b) {
    struct ::stat sa {}, sb {};
    return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_ino == sb.st_ino && sa.st_dev == sb.st_dev;
  };
  // The outputs are the objects (hard links), and read-only.
  for (const std::string id : {"train_problems", "train_plans", "train_labeled"}) {
    ASSERT_TRUE(same_inode(out / (id + ".rec"), store.object_path(hashes.at(id)))) << id;
    struct ::stat st {};
    ASSERT_EQ(::stat(store.object_path(hashes.at(id)).c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0222, 0u) << id << ": the cache object is writable";
  }
  // Three explica writers aim at three outputs: a record file, a plan file, a label file.
  auto r = run_explica("generate --count 3 --seed 9 -o " + (out / "train_problems.rec").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string gripper = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/";
  r = run_explica("plan " + gripper + "domain.pddl " + gripper + "prob01.pddl -q -o " + (out / "train_plans.rec").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_explica("labels export " + (out / "test_labeled.rec").string() + " -o " + (out / "train_labeled.rec").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string id : {"train_problems", "train_plans", "train_labeled"}) {
    EXPECT_TRUE(store.verify(hashes.at(id))) << id << ": explica's write through the output damaged its cache object";
    EXPECT_FALSE(same_inode(out / (id + ".rec"), store.object_path(hashes.at(id)))) << id << " was written in place";
  }
  // status --verify: changed on disk, the object intact; the run puts the three back from the cache.
  const auto s = run_explica("status --verify " + args(out));
  EXPECT_NE(s.output.find("output changed on disk (replaced; its cache object is intact)"), std::string::npos)
      << s.output;
  r = run_explica("run " + args(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string id : {"train_problems", "train_plans", "train_labeled"})
    EXPECT_EQ(vs::file_hash(out / (id + ".rec")), hashes.at(id)) << id;
}

}  // namespace
}  // namespace explica
