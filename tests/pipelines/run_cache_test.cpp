// The content-addressed cache and the run cache (pipelines/versioning/): an object is immutable
// once stored (a later write of its output path, by rename as every explica writer does, leaves
// it as it was); a restore refuses and removes a damaged object; a copy between caches checks the
// hash on arrival and never leaves a half-written object under its final name; run-cache entries
// are keyed by run id, pipeline and step.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/dataset_manifest.hpp"
#include "formats/output_files.hpp"
#include "pipelines/versioning/file_hash.hpp"
#include "pipelines/versioning/object_store.hpp"
#include "pipelines/versioning/run_cache.hpp"
#include "pipelines/versioning/stat_cache.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;
namespace vs = pipelines::versioning;

TEST(ObjectStore, AnObjectIsNotChangedByALaterWriteOfItsOutputPath) {
  test::ScratchDirectory scratch("explica-objects");
  const fs::path output = scratch.path() / "a.rec";
  formats::replace_file(output, "first bytes");
  const std::string hash = vs::file_hash(output);
  vs::ObjectStore store(scratch.path() / "cache");
  store.put(output, hash);
  ASSERT_TRUE(store.contains(hash));
  // The next run rewrites the output as every writer does: a new file renamed over the path.
  formats::replace_file(output, "second bytes");
  EXPECT_EQ(slurp(store.object_path(hash)), "first bytes");
  EXPECT_TRUE(store.verify(hash));
  struct ::stat st {};
  ASSERT_EQ(::stat(store.object_path(hash).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0222, 0u) << "objects are read-only";
  ASSERT_TRUE(store.restore(hash, output));
  EXPECT_EQ(slurp(output), "first bytes");
}

TEST(ObjectStore, ARestoreRefusesAndRemovesADamagedObject) {
  test::ScratchDirectory scratch("explica-objects");
  const fs::path output = scratch.path() / "a.rec";
  formats::replace_file(output, "some bytes");
  const std::string hash = vs::file_hash(output);
  vs::ObjectStore store(scratch.path() / "cache");
  store.put(output, hash);
  {
    std::fstream f(store.object_path(hash), std::ios::in | std::ios::out | std::ios::binary);  // in place, as root may
    f.put('S');
  }
  fs::remove(output);
  EXPECT_FALSE(store.restore(hash, output));
  EXPECT_FALSE(store.contains(hash));
  EXPECT_FALSE(fs::exists(output));
}

TEST(ObjectStore, ACopyChecksTheHashOnArrivalAndLeavesNoHalfObject) {
  test::ScratchDirectory scratch("explica-objects");
  const fs::path file = scratch.path() / "a.rec";
  formats::replace_file(file, "payload");
  const std::string hash = vs::file_hash(file);
  vs::ObjectStore from(scratch.path() / "from"), to(scratch.path() / "to");
  from.put(file, hash);
  EXPECT_EQ(to.copy_from(from, hash), 7u);
  EXPECT_EQ(to.copy_from(from, hash), 0u) << "only what is missing";
  EXPECT_TRUE(to.verify(hash));
  struct ::stat a {}, b {};
  ::stat(from.object_path(hash).c_str(), &a);
  ::stat(to.object_path(hash).c_str(), &b);
  EXPECT_NE(a.st_ino, b.st_ino) << "a remote keeps its own copy";
  // A damaged source object is refused: nothing under the final name, no temporary.
  vs::ObjectStore third(scratch.path() / "third");
  fs::permissions(from.object_path(hash), fs::perms::owner_write, fs::perm_options::add);
  { std::ofstream(from.object_path(hash), std::ios::binary | std::ios::app) << "!"; }
  EXPECT_THROW(third.copy_from(from, hash), std::runtime_error);
  EXPECT_FALSE(third.contains(hash));
  for (const auto& f : fs::recursive_directory_iterator(third.root()))
    EXPECT_FALSE(f.is_regular_file()) << "left behind: " << f.path();
}

TEST(RunCache, EntriesAreKeyedByRunIdPipelineAndStep) {
  test::ScratchDirectory scratch("explica-runcache");
  vs::RunCache runs(scratch.path());
  const std::string object(32, 'a');
  runs.put(vs::RunCacheEntry{"run1", "quickstart", "model", "train", 1, object, "content", 3, R"({"stage":"train"})"});
  const auto found = runs.find("run1", "quickstart", "model");
  ASSERT_TRUE(found);
  EXPECT_EQ(found->file_hash, object);
  EXPECT_EQ(found->record_count, 3u);
  EXPECT_FALSE(runs.find("run1", "fig3", "model")) << "another pipeline's header makes other bytes";
  EXPECT_FALSE(runs.find("run2", "quickstart", "model"));
  EXPECT_EQ(runs.keys().size(), 1u);
}

TEST(StatCache, AChangedFileIsHashedAgain) {
  test::ScratchDirectory scratch("explica-statcache");
  const fs::path file = scratch.path() / "a.rec";
  formats::replace_file(file, "one");
  vs::StatCache cache(scratch.path() / "stat.json");
  const std::string one = cache.hash(file);
  EXPECT_EQ(one, vs::file_hash(file));
  formats::replace_file(file, "two, longer");
  EXPECT_EQ(cache.hash(file), vs::file_hash(file));
  EXPECT_NE(cache.hash(file), one);
  cache.save();
  vs::StatCache reloaded(scratch.path() / "stat.json");
  EXPECT_EQ(reloaded.hash(file), vs::file_hash(file));
  fs::remove(file);
  EXPECT_EQ(reloaded.hash(file), "");
}

}  // namespace
}  // namespace explica
