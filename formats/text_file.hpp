#pragma once
// The one way explica opens a file a user names for reading (issue 33): PDDL domains and
// problems, plan files, tasks files, label files, CRFsuite and CoNLL text, record files, pipeline
// TOML, JSON specs and manifests, models, keys.  Every reader goes through InputFile (streams)
// or read_text_file (whole files), so each gets the same rules and the same messages:
//
//   - regular files only: a folder, a FIFO, a device or a socket is refused, never read.  The
//     file is opened with O_NONBLOCK and checked with fstat on the descriptor it opened, so a
//     FIFO with no writer cannot block the open and a file swapped between a check and the open
//     is still the file checked.  No explica command reads standard input or a stream (decided:
//     none documents one; `<(...)` and /dev/stdin are FIFOs and are refused like any other).
//   - bounded: whole-file reads stop at max_bytes (64 MiB by default); streamed readers (record
//     files, label files, CRFsuite text) bound each line or frame instead (their headers say
//     how much), since a record file may rightly be many GB.
//   - one message form, "FILE: reason": "FILE: is a FIFO (named pipe), not a regular file",
//     "FILE: is a folder, expected a tasks file", "FILE: cannot read: No such file or
//     directory" (strerror of the call that failed), "FILE: larger than 64 MB; ...".  Readers
//     that find a fault inside the file add the line ("FILE:LINE: ...").
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <istream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace explica::formats {

// A file that cannot be read; what() is "FILE: reason", reason() the part after "FILE: ".
class TextFileError : public std::runtime_error {
 public:
  TextFileError(const std::string& path, const std::string& reason)
      : std::runtime_error(path + ": " + reason), reason_(reason) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

// Largest text file read by default: 64 MiB.  The biggest IPC problem files are a few MB; the
// parser's tree holds tens of bytes per byte of input, so this also bounds its memory.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t{64} << 20;

// What a stat mode is when it is not a regular file ("a FIFO (named pipe)", "a folder", "a
// symbolic link", ...), or "" for a regular file: the refusals below and the folder walks' skip
// reports name it so.
std::string non_regular_kind(unsigned mode);

// A user's file opened for reading, checked to be a regular file (see the top of this file).
class InputFile {
 public:
  // `what` names the kind of file in messages ("tasks file", "label file").  Throws TextFileError.
  InputFile(const std::string& path, const char* what);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& path() const { return path_; }
  std::uintmax_t size() const { return size_; }  // at open time
  int descriptor() const { return fd_; }

  // The whole content; throws TextFileError when it holds more than max_bytes.
  std::string read_all(std::size_t max_bytes = kMaxTextFileBytes);
  // A buffered stream over the file, for line readers (valid while this object lives).
  std::istream& stream();
  // Hands the descriptor to a stdio FILE (the record reader's fread/fseek); the caller fcloses
  // it, and this object no longer owns the descriptor.
  std::FILE* release_to_stdio();

 private:
  class Buffer;
  std::string path_;
  std::string what_;
  int fd_ = -1;
  std::uintmax_t size_ = 0;
  std::unique_ptr<Buffer> buffer_;
  std::unique_ptr<std::istream> stream_;
};

// Why a folder walk or a glob cannot take an entry as a file (issue 33: they say what they
// skip): "a symbolic link to itself", "a symbolic link loop (...)", "a symbolic link to T, which
// does not exist", or InputFile's reason ("is a FIFO (named pipe), not a regular file (expected
// a plan file)", "cannot read: Permission denied").  nullopt when the entry opens as a regular
// file.  Opening never blocks (InputFile's O_NONBLOCK), nothing is read.
struct Unreadable {
  std::string reason;
  bool folder = false;  // a folder: walks and globs report it but never fail on one
};
std::optional<Unreadable> unreadable_entry(const std::string& path, const char* what);

// The whole file (InputFile + read_all).  `what` names it in messages ("PDDL file", "plan file").
std::string read_text_file(const std::string& path, const char* what, std::size_t max_bytes = kMaxTextFileBytes);

}  // namespace explica::formats
