// End to end: explica train / tag / cv / crf dump on a small CRFsuite text file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int code = -1;
  std::string out;
};

CommandResult run(const std::string& arguments) {
  CommandResult r;
  const std::string command = std::string(EXPLICA_BINARY) + " " + arguments + " 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

class CrfCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("explica_crf_cmd_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream data(dir_ / "train.txt");
    // "x" copies the previous label: only transitions tell.
    for (int s = 0; s < 40; ++s) {
      data << "A\tis_a\tbias\nB\tis_b\tbias\n" << (s % 2 ? "B" : "A") << "\tis_" << (s % 2 ? "b" : "a")
           << "\tbias:0.5\n\n";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(CrfCommands, TrainTagDumpAndVerify) {
  const std::string model = path("m.model");
  ASSERT_EQ(run("train " + path("train.txt") + " -o " + model + " -p c2=0.1").code, 0);
  const CommandResult tagged = run("tag -m " + model + " " + path("train.txt"));
  ASSERT_EQ(tagged.code, 0);
  // 40 sequences of 3 labels, each followed by a blank line.
  EXPECT_EQ(tagged.out.substr(0, 8), "A\nB\nA\n\nA");
  EXPECT_EQ(std::count(tagged.out.begin(), tagged.out.end(), '\n'), 40 * 4);
  const CommandResult evaluated = run("tag -qt -m " + model + " " + path("train.txt"));
  EXPECT_NE(evaluated.out.find("accuracy 1.0000"), std::string::npos) << evaluated.out;
  const CommandResult dump = run("crf dump " + model);
  EXPECT_EQ(dump.code, 0);
  EXPECT_NE(dump.out.find("is_a --> A"), std::string::npos);
  EXPECT_NE(dump.out.find("c2 = 0.1"), std::string::npos);
  EXPECT_EQ(run("records verify " + model).code, 0);
}

TEST_F(CrfCommands, BadInputExitsTwo) {
  EXPECT_EQ(run("train " + path("train.txt") + " -o " + path("m.model") + " -p nonsense=1").code, 2);
  EXPECT_EQ(run("train " + path("missing.txt") + " -o " + path("m.model")).code, 2);
  EXPECT_EQ(run("tag -m " + path("train.txt") + " " + path("train.txt")).code, 2);  // not a model
  EXPECT_EQ(run("cv -k 50 " + path("train.txt")).code, 2);                          // 40 groups < 50 folds
}

TEST_F(CrfCommands, CrossValidationPrintsFoldsAndSpread) {
  const CommandResult cv = run("cv -k 4 -p max_iterations=20 " + path("train.txt"));
  ASSERT_EQ(cv.code, 0);
  EXPECT_NE(cv.out.find("fold 3"), std::string::npos);
  EXPECT_NE(cv.out.find("accuracy"), std::string::npos);
  EXPECT_NE(cv.out.find("±"), std::string::npos);
}

}  // namespace
