// Append + fsync files and the journal's event lines (label_journal.hpp).
#include "pipelines/serve/label_journal.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "formats/json_fields.hpp"
#include "formats/json_lines.hpp"
#include "formats/output_files.hpp"
#include "formats/text_file.hpp"

namespace explica::pipelines::serve {
namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& path) {
  throw std::runtime_error(path.string() + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

AppendOnlyFile::AppendOnlyFile(const std::filesystem::path& path, std::vector<std::string>& lines) : path_(path) {
  lines.clear();
  std::error_code error;
  // Read back, cut and appended to: only a regular file (a link to one is followed) can be a
  // journal; a FIFO would block the read, a device lose the labels.  The reader below refuses
  // anything else with what it is (a dangling link counts as there: "cannot read").
  const bool existed = std::filesystem::exists(std::filesystem::symlink_status(path, error));
  std::uintmax_t keep = 0;
  bool complete_last_line = false;
  if (existed) {
    // Through the one reader (formats/text_file.hpp): a folder or a FIFO is refused before the
    // open for appending below could block on it.  Decided: 1 GiB at most, a few hundred
    // thousand finished plans of labels.
    std::string text;
    try {
      text = formats::read_text_file(path.string(), "label file", std::size_t{1} << 30);
    } catch (const formats::TextFileError& e) {
      throw std::runtime_error(e.what());
    }
    formats::JsonLinesText split = formats::split_json_lines(text);
    warning_ = formats::torn_line_warning(path.string(), split);  // before the lines move out
    lines = std::move(split.lines);
    keep = split.kept_bytes;  // the torn tail, if any, was never acknowledged
    complete_last_line = split.missing_newline;
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("cannot open for appending", path);
  if (existed && std::filesystem::file_size(path, error) != keep) {
    if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0 || ::fsync(fd_) != 0) fail("cannot cut a torn last line", path);
  }
  if (complete_last_line) append("");  // the missing newline, so the next line starts clean
  if (!existed) formats::fsync_folder(path.parent_path());
}

AppendOnlyFile::~AppendOnlyFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendOnlyFile::append(const std::string& line) {
  const std::string bytes = line + '\n';
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("cannot append", path_);
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd_) != 0) fail("cannot fsync", path_);
}

formats::Json journal_line(const JournalEvent& e) {
  formats::Json j;
  j["event"] = e.event;
  if (e.event == "model") {
    if (e.details.is_object())
      for (const auto& [key, value] : e.details.items()) j[key] = value;
    return j;
  }
  j["annotator"] = e.annotator;
  if (e.event == "join") j["token_digest"] = e.token_digest;
  if (e.event != "join") j["plan_id"] = e.plan_id;
  if (e.event == "label") {
    j["step"] = e.step;
    j["current"] = e.current;
    j["next"] = e.next;
  }
  if (e.event == "assign" && e.details.is_object())
    for (const auto& [key, value] : e.details.items()) j[key] = value;
  return j;
}

JournalEvent parse_journal_line(const std::string& line, const std::string& source, std::size_t line_number) {
  const std::string where = source + ":" + std::to_string(line_number) + ": ";
  JournalEvent e;
  try {
    const auto j = formats::parse_ordered_json_text(line, where);
    const formats::JsonFields<formats::Json> f(j, where);
    e.event = f.string("event");
    if (e.event == "model") {
      e.details = formats::Json::object();
      for (const auto& [key, value] : j.items())
        if (key != "event") e.details[key] = value;
      if (e.details.contains("version")) f.unsigned_integer("version");
      return e;
    }
    e.annotator = f.string("annotator");
    if (e.event == "assign") {
      e.plan_id = f.string("plan_id");
      e.details = formats::Json::object();
      for (const auto& [key, value] : j.items())
        if (key != "event" && key != "annotator" && key != "plan_id") e.details[key] = value;
      if (e.details.contains("model_version")) f.unsigned_integer("model_version");
    } else if (e.event == "join") {
      e.token_digest = f.string("token_digest");
    } else if (e.event == "label" || e.event == "finish") {
      e.plan_id = f.string("plan_id");
      if (e.event == "label") {
        e.step = f.unsigned_integer("step");
        e.current = f.strings("current");
        e.next = f.strings("next");
      }
    } else {
      throw std::invalid_argument(where + "not a journal event: unknown event '" + e.event + "'");
    }
  } catch (const formats::JsonFieldError& ex) {
    throw std::invalid_argument(std::string(ex.what()) + " (not a journal event)");
  }
  return e;
}

}  // namespace explica::pipelines::serve
