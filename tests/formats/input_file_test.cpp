// The one reader of a user's files (formats/text_file.hpp, issue 33): a FIFO, a folder, a device
// or a socket is refused at once with "FILE: is ..., not a regular file" (a FIFO with no writer
// never blocks the open), a symbolic link to a regular file is read, whole-file reads are
// bounded, and the folder walks' reasons name symbolic link loops, self-links and dangling links.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "formats/file_glob.hpp"
#include "formats/json_fields.hpp"
#include "formats/json_file.hpp"
#include "formats/label_files.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/text_file.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::formats {
namespace {

namespace fs = std::filesystem;

class InputFiles : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch{"explica-input-files"};
  fs::path file(const std::string& name, const std::string& text) {
    const fs::path p = scratch.path() / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path fifo(const std::string& name) {
    const fs::path p = scratch.path() / name;
    EXPECT_EQ(::mkfifo(p.c_str(), 0644), 0) << std::strerror(errno);
    return p;
  }
  // The message of what `read` throws, and that it came back within 2 s (a FIFO never blocks).
  template <class F>
  std::string refusal(F read) {
    const auto start = std::chrono::steady_clock::now();
    std::string message = "(nothing thrown)";
    try {
      read();
    } catch (const std::exception& e) {
      message = e.what();
    }
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
    return message;
  }
};

TEST_F(InputFiles, AFifoIsRefusedAtOnceByEveryKindOfReader) {
  const std::string f = fifo("input").string();
  const std::string expected = f + ": is a FIFO (named pipe), not a regular file";
  EXPECT_EQ(refusal([&] { read_text_file(f, "PDDL file"); }).rfind(expected, 0), 0u);
  EXPECT_EQ(refusal([&] { InputFile in(f, "label file"); }).rfind(expected, 0), 0u);
  EXPECT_EQ(refusal([&] { read_label_file(f); }).rfind(expected, 0), 0u);
  EXPECT_EQ(refusal([&] { read_json_file(f); }).rfind(expected, 0), 0u);
  EXPECT_NE(refusal([&] { RecordFileReader reader(f); }).find(f + ": is a FIFO (named pipe)"), std::string::npos);
}

TEST_F(InputFiles, FoldersDevicesAndSocketsAreNamedForWhatTheyAre) {
  EXPECT_EQ(refusal([&] { read_text_file(scratch.path().string(), "tasks file"); }),
            scratch.path().string() + ": is a folder, expected a tasks file");
  EXPECT_EQ(refusal([] { read_text_file("/dev/zero", "plan file"); }),
            "/dev/zero: is a character device, not a regular file (expected a plan file)");
  const fs::path socket_path = scratch.path() / "s.sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strncpy(address.sun_path, socket_path.c_str(), sizeof address.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  EXPECT_EQ(refusal([&] { read_text_file(socket_path.string(), "plan file"); }),
            socket_path.string() + ": is a socket, not a regular file (expected a plan file)");
  ::close(fd);
  EXPECT_EQ(refusal([&] { read_text_file((scratch.path() / "none").string(), "plan file"); }),
            (scratch.path() / "none").string() + ": cannot read: No such file or directory");
}

TEST_F(InputFiles, RegularFilesAndLinksToThemAreReadWithinTheBound) {
  const fs::path p = file("plan.txt", "(move a b)\n");
  fs::create_symlink(p, scratch.path() / "link.txt");
  EXPECT_EQ(read_text_file((scratch.path() / "link.txt").string(), "plan file"), "(move a b)\n");
  InputFile in(p.string(), "plan file");
  std::string line;
  std::getline(in.stream(), line);
  EXPECT_EQ(line, "(move a b)");
  EXPECT_EQ(refusal([&] { read_text_file(p.string(), "plan file", 4); }),
            p.string() + ": larger than 4 bytes; explica reads a plan file of at most 4 bytes");
  fs::create_symlink(fifo("pipe"), scratch.path() / "to-pipe");  // a link to a FIFO: the FIFO is refused
  EXPECT_NE(refusal([&] { read_text_file((scratch.path() / "to-pipe").string(), "plan file"); }).find("is a FIFO"),
            std::string::npos);
}

TEST_F(InputFiles, WalksLearnWhyAnEntryCannotBeRead) {
  const fs::path self = scratch.path() / "self.pddl";
  fs::create_symlink("self.pddl", self);
  fs::create_symlink("b.pddl", scratch.path() / "a.pddl");
  fs::create_symlink("a.pddl", scratch.path() / "b.pddl");
  fs::create_symlink("gone.pddl", scratch.path() / "dangling.pddl");
  fifo("fifo.pddl");
  file("good.pddl", "(define)");
  EXPECT_EQ(unreadable_entry(self.string(), "PDDL file")->reason, "a symbolic link to itself");
  EXPECT_EQ(unreadable_entry((scratch.path() / "a.pddl").string(), "PDDL file")->reason.rfind("a symbolic link loop", 0), 0u);
  EXPECT_EQ(unreadable_entry((scratch.path() / "dangling.pddl").string(), "PDDL file")->reason,
            "a symbolic link to gone.pddl, which does not exist");
  EXPECT_EQ(unreadable_entry((scratch.path() / "fifo.pddl").string(), "PDDL file")->reason,
            "is a FIFO (named pipe), not a regular file (expected a PDDL file)");
  EXPECT_FALSE(unreadable_entry((scratch.path() / "good.pddl").string(), "PDDL file"));
  EXPECT_TRUE(unreadable_entry(scratch.path().string(), "PDDL file")->folder);
  const FileGlobMatch match = match_file_glob((scratch.path() / "*.pddl").string(), "PDDL file");
  ASSERT_EQ(match.files.size(), 1u);
  EXPECT_EQ(match.files[0].filename(), "good.pddl");
  EXPECT_EQ(match.skipped.size(), 5u);  // a, b, dangling, fifo, self: each with its reason
}

TEST(JsonErrors, ParseErrorsGiveLineAndColumnNotTheLibrarysTag) {
  try {
    parse_json_text("{\n  \"a\": 1,\n  \"b\": \n", "spec.json: ");
    FAIL() << "parsed";
  } catch (const JsonFieldError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("spec.json: not JSON: line 4, column 1: ", 0), 0u) << m;
    EXPECT_EQ(m.find("[json.exception"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace explica::formats
