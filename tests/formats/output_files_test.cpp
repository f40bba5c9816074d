// What every writer does with its target (formats/output_files.hpp): a regular file is replaced
// by rename, a symbolic link written through, a character device or FIFO written in place and
// never renamed over, a folder, socket or block device refused.  Each kind against each writer
// of formats/ (replace_file, record files, label files, manifests).  The device cases need root
// (mknod); they make their own twin of /dev/null in the scratch folder, never touch the real one.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <string>

#include "formats/dataset_manifest.hpp"
#include "formats/label_files.hpp"
#include "formats/output_files.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/record_file_writer.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::formats {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void spit(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

mode_t kind_of(const fs::path& path) {
  struct stat status {};
  EXPECT_EQ(::lstat(path.c_str(), &status), 0) << path;
  return status.st_mode & S_IFMT;
}

ino_t inode_of(const fs::path& path) {
  struct stat status {};
  EXPECT_EQ(::stat(path.c_str(), &status), 0) << path;
  return status.st_ino;
}

std::size_t entries_in(const fs::path& folder) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(folder), fs::directory_iterator()));
}

// One writer of formats/, as a pipeline or command calls it.
struct Writer {
  const char* name;
  std::function<void(const fs::path&)> write;
};

const std::vector<Writer>& writers() {
  static const std::vector<Writer> all = {
      {"replace_file", [](const fs::path& p) { replace_file(p, "plan text\n"); }},
      {"record_file",
       [](const fs::path& p) {
         RecordFileWriter writer(p, FileHeader{});
         writer.append("payload");
         writer.commit();
       }},
      {"label_file",
       [](const fs::path& p) {
         PlanLabels plan;
         plan.plan_id = "p1";
         write_label_file(p, {plan}, LabelFileFormat::json_lines);
       }},
      {"manifest",
       [](const fs::path& p) {
         DatasetManifest manifest;
         manifest.pipeline = "x";
         manifest.save(p);
       }},
  };
  return all;
}

class OutputFilesTest : public ::testing::TestWithParam<std::size_t> {
 protected:
  const Writer& writer() const { return writers()[GetParam()]; }
  test::ScratchDirectory scratch_{"output-files"};
  fs::path dir_ = scratch_.path();
};

TEST_P(OutputFilesTest, ReplacesARegularFileByRenameNeverInPlace) {
  const fs::path target = dir_ / "out";
  spit(target, "old");
  const fs::path other_name = dir_ / "hard-link";  // as a cache object shares the output's inode
  fs::create_hard_link(target, other_name);
  const ino_t before = inode_of(target);
  writer().write(target);
  EXPECT_NE(inode_of(target), before);
  EXPECT_EQ(slurp(other_name), "old") << "the other name of the inode changed: written in place";
  EXPECT_NE(slurp(target), "old");
  EXPECT_EQ(entries_in(dir_), 2u) << "a temporary was left";
}

TEST_P(OutputFilesTest, WritesThroughASymbolicLinkAndKeepsTheLink) {
  fs::create_directories(dir_ / "real");
  spit(dir_ / "real" / "file", "old");
  fs::create_symlink("real/file", dir_ / "link");
  writer().write(dir_ / "link");
  EXPECT_EQ(kind_of(dir_ / "link"), S_IFLNK);
  EXPECT_EQ(fs::read_symlink(dir_ / "link"), "real/file");
  EXPECT_NE(slurp(dir_ / "real" / "file"), "old");
  EXPECT_EQ(entries_in(dir_ / "real"), 1u);
}

TEST_P(OutputFilesTest, ADanglingLinkCreatesTheFileItNames) {
  fs::create_symlink("made-by-write", dir_ / "link");
  writer().write(dir_ / "link");
  EXPECT_EQ(kind_of(dir_ / "link"), S_IFLNK);
  EXPECT_EQ(kind_of(dir_ / "made-by-write"), S_IFREG);
  EXPECT_FALSE(slurp(dir_ / "made-by-write").empty());
}

TEST_P(OutputFilesTest, WritesAFifoInPlace) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto read = std::async(std::launch::async, [&] { return slurp(fifo); });
  writer().write(fifo);
  EXPECT_FALSE(read.get().empty()) << "the reader of the FIFO got nothing";
  EXPECT_EQ(kind_of(fifo), S_IFIFO);
  EXPECT_EQ(entries_in(dir_), 1u);
}

TEST_P(OutputFilesTest, WritesACharacterDeviceInPlace) {
  if (::geteuid() != 0) GTEST_SKIP() << "making a character device (mknod) needs root";
  const fs::path null_twin = dir_ / "null";  // the device numbers of /dev/null
  ASSERT_EQ(::mknod(null_twin.c_str(), S_IFCHR | 0666, ::makedev(1, 3)), 0) << std::strerror(errno);
  writer().write(null_twin);
  EXPECT_EQ(kind_of(null_twin), S_IFCHR) << "the device was replaced";
  EXPECT_EQ(entries_in(dir_), 1u);
  // Through a link too (as /dev/stdout is one).
  fs::create_symlink(null_twin, dir_ / "to-null");
  writer().write(dir_ / "to-null");
  EXPECT_EQ(kind_of(null_twin), S_IFCHR);
  EXPECT_EQ(kind_of(dir_ / "to-null"), S_IFLNK);
}

TEST_P(OutputFilesTest, RefusesAFolderASocketAndABlockDevice) {
  fs::create_directories(dir_ / "folder");
  try {
    writer().write(dir_ / "folder");
    FAIL() << "wrote over a folder";
  } catch (const OutputFileError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir_ / "folder").string() + ": is a folder (explica writes regular files, character devices and FIFOs)");
  }
  const fs::path socket_path = dir_ / "sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  ASSERT_LT(socket_path.string().size(), sizeof(address.sun_path));
  std::strcpy(address.sun_path, socket_path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)), 0);
  EXPECT_THROW(writer().write(socket_path), OutputFileError);
  EXPECT_EQ(kind_of(socket_path), S_IFSOCK);
  ::close(fd);
  if (::geteuid() == 0) {
    const fs::path block = dir_ / "block";
    ASSERT_EQ(::mknod(block.c_str(), S_IFBLK | 0600, ::makedev(7, 200)), 0);
    try {
      writer().write(block);
      FAIL() << "wrote a block device";
    } catch (const OutputFileError& e) {
      EXPECT_NE(std::string(e.what()).find("is a block device"), std::string::npos) << e.what();
    }
    EXPECT_EQ(kind_of(block), S_IFBLK);
  }
}

TEST_P(OutputFilesTest, RefusesALinkLoopAndALinkIntoAMissingFolder) {
  fs::create_symlink("b", dir_ / "a");
  fs::create_symlink("a", dir_ / "b");
  EXPECT_THROW(writer().write(dir_ / "a"), OutputFileError);
  fs::create_symlink("no/such/folder/file", dir_ / "c");
  try {
    writer().write(dir_ / "c");
    FAIL();
  } catch (const OutputFileError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

std::string writer_name(const ::testing::TestParamInfo<std::size_t>& param) { return writers()[param.param].name; }

INSTANTIATE_TEST_SUITE_P(EveryWriter, OutputFilesTest, ::testing::Range<std::size_t>(0, 4), writer_name);

TEST(InstallFile, RefusesADeviceOrFifoAndLeavesNoTemporary) {
  test::ScratchDirectory scratch("install-file");
  const fs::path fifo = scratch.path() / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  bool filled = false;
  EXPECT_THROW(install_file(fifo, [&](const fs::path&) { filled = true; }), OutputFileError);
  EXPECT_FALSE(filled);
  EXPECT_EQ(kind_of(fifo), S_IFIFO);
  // A fill that fails leaves neither the temporary nor a changed target.
  spit(scratch.path() / "out", "old");
  EXPECT_THROW(install_file(scratch.path() / "out",
                            [](const fs::path& temporary) {
                              spit(temporary, "half");
                              throw std::runtime_error("copy failed");
                            }),
               std::runtime_error);
  EXPECT_EQ(slurp(scratch.path() / "out"), "old");
  EXPECT_EQ(entries_in(scratch.path()), 2u);
}

TEST(OutputFile, AnAbandonedWriteLeavesTheTargetAsItWas) {
  test::ScratchDirectory scratch("output-file");
  const fs::path target = scratch.path() / "out";
  spit(target, "old");
  {
    OutputFile out(target);
    out.write("new, never committed");
  }
  EXPECT_EQ(slurp(target), "old");
  EXPECT_EQ(entries_in(scratch.path()), 1u);
}

}  // namespace
}  // namespace explica::formats
