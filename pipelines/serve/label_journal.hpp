#pragma once
// The durable side of `explica serve`: nothing the server acknowledged is lost, even to SIGKILL
// or a power cut.
//
// AppendOnlyFile: one line at a time, write(2) with O_APPEND, then fsync(2), before the caller
// answers the request.  On open, the rule of formats/json_lines.hpp: a last line without its
// newline (a write the crash cut short, never acknowledged) is cut off with a warning, so the
// next append starts on a clean line; a last line that is a whole JSON object only lacks its
// newline (a label file written by hand) and gets one.
//
// The journal (LABELS.jsonl.journal, JSON Lines) records every event as it happens:
//   {"event":"join","annotator":"ann","token_digest":"..."}
//   {"event":"label","annotator":"ann","plan_id":"p1","step":3,"current":["COLLECT"],"next":[]}
//   {"event":"finish","annotator":"ann","plan_id":"p1"}
// Replaying it rebuilds the server's whole state: annotators, every step label (the last one
// given for a step wins) and which plans each annotator finished.
// With --order uncertainty or random (plan_order.hpp) two more events say why each plan went to
// whom, and which model chose it (never written in the default file order):
//   {"event":"assign","annotator":"ann","plan_id":"p7","order":"uncertainty","strategy":"entropy",
//    "score":0.41,"uncertainty":0.52,"density":0.79,"model_version":2}
//   {"event":"model","version":2,"sequences":10,"plans":10}   (a retraining finished; or
//   {"event":"model","error":"..."} when it failed and the version before stays in use)
// An assign event is written before the page is told the plan, so a restart gives the annotator
// the same plan again.
//
// The label file (LABELS.jsonl) is the exact JSON Lines format `explica labels import` reads
// (formats/label_files.hpp): one line per finished plan, appended when an annotator finishes
// it, with an extra "annotator" key the reader ignores.  A plan_id may appear only once in such
// a file, so when several annotators label one plan the first to finish it writes the line;
// every annotator's labels stay in the journal (agreement, summary, GET /api/export).  On start
// the label file is completed from the journal (a finish whose line the crash kept from the
// label file is written then).
#include <filesystem>
#include <string>
#include <vector>

#include "formats/json_view.hpp"

namespace explica::pipelines::serve {

class AppendOnlyFile {
 public:
  // Creates the file when missing (and fsyncs its folder); returns the complete lines already in
  // it through `lines`.  Throws std::runtime_error naming the file.
  AppendOnlyFile(const std::filesystem::path& path, std::vector<std::string>& lines);
  ~AppendOnlyFile();
  AppendOnlyFile(const AppendOnlyFile&) = delete;
  AppendOnlyFile& operator=(const AppendOnlyFile&) = delete;

  // Appends `line` and '\n' and fsyncs; throws std::runtime_error (the caller answers 500).
  void append(const std::string& line);
  const std::filesystem::path& path() const { return path_; }
  // Non-empty when a torn last line was cut on open: "FILE: line N is torn (...): dropped".
  const std::string& warning() const { return warning_; }

 private:
  std::filesystem::path path_;
  std::string warning_;
  int fd_ = -1;
};

struct JournalEvent {
  std::string event;  // join | label | finish | assign | model
  std::string annotator, token_digest, plan_id;
  std::size_t step = 0;
  std::vector<std::string> current, next;
  // assign: the reason's fields after plan_id (order, strategy, score, ...); model: every field
  // after "event".  An object, kept in its order; null for the other events.
  formats::Json details;
};

formats::Json journal_line(const JournalEvent& e);
// Throws std::invalid_argument naming file:line for a line that is not a journal event.
JournalEvent parse_journal_line(const std::string& line, const std::string& source, std::size_t line_number);

}  // namespace explica::pipelines::serve
