// The commands' `-o` against targets that are not regular files, as a user (root, as the
// README's set-up is) would give them: `explica plan D P -o /dev/null` must leave /dev/null the
// character device it is (renaming over it once replaced it by a regular file and broke every
// later program of the machine), `-o /dev/stdout` streams, a record file or label export to a
// FIFO reaches its reader, and a folder is refused with exit 2.  The formats-level matrix (every
// writer against every kind of target) is tests/formats/output_files_test.cpp.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <string>

#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

namespace fs = std::filesystem;

const std::string kDomain = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/blocks/domain.pddl";
const std::string kProblem = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/blocks/probBLOCKS-4-0.pddl";

bool is_character_device(const char* path) {
  struct stat status {};
  return ::lstat(path, &status) == 0 && S_ISCHR(status.st_mode);
}

// Puts /dev/null back if a regression replaced it, so one failing test does not break the
// machine for every test after it.
struct DevNullGuard {
  ~DevNullGuard() {
    if (is_character_device("/dev/null") || ::geteuid() != 0) return;
    ::unlink("/dev/null");
    ::mknod("/dev/null", S_IFCHR | 0666, ::makedev(1, 3));
    ::chmod("/dev/null", 0666);
  }
};

TEST(OutputTargets, PlanToDevNullLeavesTheDevice) {
  if (::geteuid() != 0) GTEST_SKIP() << "the case is root's: only root can rename over /dev/null";
  ASSERT_TRUE(is_character_device("/dev/null"));
  DevNullGuard guard;
  const auto result = run_explica("plan " + kDomain + " " + kProblem + " -o /dev/null");
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(is_character_device("/dev/null")) << "/dev/null was replaced by the plan's writer";
  // And through the record writer and a manifest-writing command.
  ScratchDirectory scratch("output-targets");
  const auto generated = run_explica("generate --count 2 --seed 1 -o /dev/null");
  EXPECT_EQ(generated.exit_code, 0) << generated.output;
  EXPECT_TRUE(is_character_device("/dev/null"));
  for (const auto& entry : fs::directory_iterator("/dev"))
    EXPECT_EQ(entry.path().filename().string().find("null.tmp-"), std::string::npos) << entry.path();
}

TEST(OutputTargets, PlanToDevStdoutStreamsThePlan) {
  const auto result = run_shell(std::string(EXPLICA_BINARY) + " plan " + kDomain + " " + kProblem +
                                " -o /dev/stdout 2>/dev/null | cat");
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.output.find("(pick-up"), std::string::npos) << result.output;
}

TEST(OutputTargets, ARecordFileReachesTheReaderOfAFifo) {
  ScratchDirectory scratch("output-targets");
  const fs::path fifo = scratch.path() / "problems.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto copy = std::async(std::launch::async, [&] {
    // Bounded: if explica died before opening the FIFO, cat would wait for a writer forever.
    return run_shell("timeout 60 cat " + fifo.string() + " > " + (scratch.path() / "copy.rec").string());
  });
  const auto result = run_explica("generate --count 3 --seed 1 -o " + fifo.string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(copy.get().exit_code, 0);
  const auto verified = run_explica("records verify " + (scratch.path() / "copy.rec").string());
  EXPECT_EQ(verified.exit_code, 0) << verified.output;
  struct stat status {};
  ASSERT_EQ(::lstat(fifo.c_str(), &status), 0);
  EXPECT_TRUE(S_ISFIFO(status.st_mode));
}

TEST(OutputTargets, AFolderIsRefusedWithTheReason) {
  ScratchDirectory scratch("output-targets");
  const auto result = run_explica("plan " + kDomain + " " + kProblem + " -o " + scratch.path().string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find(scratch.path().string() + ": is a folder"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace explica::test
