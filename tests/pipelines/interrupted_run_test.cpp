// An output folder survives what happens to a run (issue 15, items 7, 10, 11): a second run into
// a locked folder exits 2 naming the PID holding it (or waits with --wait), a lock left by a
// killed process blocks nothing, a full disk leaves the manifest as it was (never empty, never a
// temporary), and a run killed by SIGINT, SIGTERM or SIGKILL at 20 random moments leaves only
// outputs that verify, no temporary after the next run, and the same bytes as a clean run.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "formats/dataset_manifest.hpp"
#include "formats/output_files.hpp"
#include "formats/record_file_reader.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;
using test::run_explica;

bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

const std::string kTiny =
    " --set train_problems.count=12 --set test_problems.count=4 --set test_problems.max_hidden=2";

std::map<std::string, std::string> outputs(const fs::path& out) {
  std::map<std::string, std::string> files;
  for (const auto& f : fs::directory_iterator(out))
    if (f.path().extension() == ".rec") files[f.path().filename().string()] = slurp(f.path());
  return files;
}

std::vector<fs::path> temporaries(const fs::path& out) {
  std::vector<fs::path> found;
  for (const auto& f : fs::recursive_directory_iterator(out))
    if (f.path().filename().string().find(".tmp-") != std::string::npos) found.push_back(f.path());
  return found;
}

std::string run_args(const fs::path& out) { return "run quickstart --out " + out.string() + kTiny; }

// Holds OUT/.explica/lock as a run does, with `text` as the holder.
int hold_lock(const fs::path& out, const std::string& text) {
  fs::create_directories(out / ".explica");
  const int fd = ::open((out / ".explica" / "lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  EXPECT_GE(fd, 0);
  EXPECT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(::ftruncate(fd, 0), 0);
  EXPECT_EQ(::write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  return fd;
}

TEST(OutputFolderLock, ASecondRunExitsTwoNamingTheHolderOrWaits) {
  test::ScratchDirectory scratch("explica-lock");
  const fs::path out = scratch.path() / "out";
  const std::string holder = "PID " + std::to_string(::getpid()) + " (explica run quickstart)\n";
  const int fd = hold_lock(out, holder);
  const auto refused = run_explica(run_args(out));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("in use by PID " + std::to_string(::getpid())), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--wait"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(out / "manifest.json"));
  std::thread release([fd] {
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    ::close(fd);
  });
  const auto waited = run_explica(run_args(out) + " --wait");
  release.join();
  EXPECT_EQ(waited.exit_code, 0) << waited.output;
  EXPECT_NE(waited.output.find("waiting for PID"), std::string::npos) << waited.output;
  EXPECT_TRUE(fs::exists(out / "manifest.json"));
}

TEST(OutputFolderLock, ALockLeftByAKilledProcessBlocksNothing) {
  test::ScratchDirectory scratch("explica-lock");
  const fs::path out = scratch.path() / "out";
  fs::create_directories(out / ".explica");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int fd = ::open((out / ".explica" / "lock").c_str(), O_RDWR | O_CREAT, 0644);
    ::flock(fd, LOCK_EX);
    const std::string text = "PID " + std::to_string(::getpid()) + " (explica run)\n";
    [[maybe_unused]] auto n = ::write(fd, text.data(), text.size());
    ::raise(SIGSTOP);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, WUNTRACED), child);
  ASSERT_TRUE(WIFSTOPPED(status));
  ::kill(child, SIGKILL);
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const auto r = run_explica(run_args(out));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

// A small tmpfs mounted by the test (root only); the reason when mounting is not allowed.
class FullDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(mount_);
    if (::mount("tmpfs", mount_.c_str(), "tmpfs", 0, "size=6m") != 0)
      GTEST_SKIP() << "cannot mount a tmpfs at " << mount_ << " (" << std::strerror(errno)
                   << "): the full-disk test needs root in a mount namespace that allows it";
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(mount_.c_str(), MNT_DETACH);
  }
  // Fills the file system up to its last byte.
  void fill() {
    std::ofstream filler(mount_ / "filler", std::ios::binary | std::ios::app);
    const std::string block(4096, 'x');
    while (filler.write(block.data(), block.size())) filler.flush();
    std::ofstream crumbs(mount_ / "crumbs", std::ios::binary | std::ios::app);
    while (crumbs.put('x')) crumbs.flush();
  }
  test::ScratchDirectory scratch_{"explica-fulldisk"};
  fs::path mount_ = scratch_.path() / "mnt";
  bool mounted_ = false;
};

TEST_F(FullDisk, AManifestThatCannotBeWrittenLeavesTheOldOneAndNoTemporary) {
  const fs::path path = mount_ / "manifest.json";
  formats::DatasetManifest m;
  m.pipeline = "p";
  m.steps["a"] = formats::ManifestEntry{"generate", 1, "r", "a.rec", "c", 1, 0, "f", ""};
  m.save(path);
  const std::string before = slurp(path);
  fill();
  for (int k = 0; k < 200; ++k)
    m.steps["step" + std::to_string(k)] = formats::ManifestEntry{"generate", 1, std::string(200, 'r'), "a.rec", "c", 1, 0, "f", ""};
  EXPECT_THROW(m.save(path), formats::OutputFileError);
  EXPECT_EQ(slurp(path), before);
  for (const auto& f : fs::directory_iterator(mount_))
    EXPECT_EQ(f.path().filename().string().find(".tmp-"), std::string::npos) << f.path();
}

TEST_F(FullDisk, ARunOnAFullDiskFailsAndLeavesAFolderStatusCanRead) {
  const fs::path out = mount_ / "out";
  const auto first = run_explica(run_args(out));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  fill();
  const auto full = run_explica(run_args(out) + " --set model.c2=0.5");
  EXPECT_EQ(full.exit_code, 2) << full.output;
  EXPECT_NE(full.output.find("No space left on device"), std::string::npos) << full.output;
  const auto status = run_explica("status quickstart --out " + out.string() + kTiny);
  EXPECT_EQ(status.exit_code, 0) << "the manifest and outputs are still the first run's\n" << status.output;
  fs::remove(mount_ / "filler");
  fs::remove(mount_ / "crumbs");
  const auto again = run_explica(run_args(out) + " --set model.c2=0.5");
  EXPECT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(temporaries(out).empty());
}

TEST(InterruptedRun, KilledAtTwentyRandomMomentsLosesNothing) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  test::ScratchDirectory scratch("explica-kill");
  const fs::path reference = scratch.path() / "reference";
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(run_explica(run_args(reference)).exit_code, 0);
  const auto clean_ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - start).count();
  const auto expected = outputs(reference);
  std::mt19937 random(20261216);
  const int signals[] = {SIGINT, SIGTERM, SIGKILL};
  const fs::path out = scratch.path() / "out";
  for (int k = 0; k < 20; ++k) {
    SCOPED_TRACE("kill " + std::to_string(k));
    // Half the kills hit a fresh folder, half one the previous kill left (a resumed run).
    if (k % 2 == 0) fs::remove_all(out);
    const auto delay = std::uniform_int_distribution<long>(0, std::max<long>(1, clean_ms))(random);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      const std::string o = out.string();
      ::execl(EXPLICA_BINARY, EXPLICA_BINARY, "run", "quickstart", "--out", o.c_str(), "--set",
              "train_problems.count=12", "--set", "test_problems.count=4", "--set", "test_problems.max_hidden=2",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay));
    ::kill(child, signals[k % 3]);
    int status = 0;
    ::waitpid(child, &status, 0);
    // Every output present verifies; the manifest reads.
    if (fs::exists(out)) {
      for (const auto& f : fs::directory_iterator(out)) {
        if (f.path().extension() != ".rec") continue;
        EXPECT_NO_THROW({
          formats::RecordFileReader reader(f.path());
          std::string_view payload;
          while (reader.next(payload)) {
          }
        }) << f.path();
      }
      EXPECT_NO_THROW(formats::DatasetManifest::load(out / "manifest.json"));
    }
    if (k % 2 == 0) continue;  // the next kill interrupts the resumed run
    const auto next = run_explica(run_args(out));
    ASSERT_EQ(next.exit_code, 0) << next.output;
    EXPECT_EQ(outputs(out), expected);
    EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
    const auto status_after = run_explica("status quickstart --out " + out.string() + kTiny);
    EXPECT_EQ(status_after.exit_code, 0) << status_after.output;
  }
}

}  // namespace
}  // namespace explica
