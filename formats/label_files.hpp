#pragma once
// Human label files: how annotators' (current, next) labels come in and go out.
//
// JSON Lines, one plan a line (the documented exchange format):
//   {"plan_id": "p1", "labels": [{"current": ["START"], "next": ["C"]}, {"current": ["C"], "next": ["S"]},
//                                {"current": [], "next": []}]}
// Entry 0 is a_0 (the null START action); an empty list is ∅; a list of several tasks is a
// multi-label.  Blank lines are skipped; keys other than plan_id and labels (and, per step,
// current and next) are ignored so that annotation tools may add their own.
//
// CSV, for spreadsheets: a header row `plan_id,step,current,next`, then one row per step;
// step counts 0, 1, 2, ... within a plan and a plan's rows are contiguous; a label's tasks are
// joined by '|' and ∅ is an empty cell.  Fields are quoted as RFC 4180 says when they hold a
// comma, a quote or a line break.
//
// Sets (the paper's L = 2^T: an action serving several tasks at once, or several candidate next
// tasks): JSON lists every task of the set, ["COLLECT", "OBSERVE"]; CSV joins them with '|',
// COLLECT|OBSERVE.  Order carries no meaning (stages compare sets; the CRF label is the sorted
// C+O, stages/label_encoding.hpp) and is kept as written, so files round-trip byte for byte;
// a task listed twice counts once (accepted, as files written before sets were documented may
// hold such labels).  Task names must not be "-" nor contain '+', '>' or
// '|', which the CRF label encoding and CSV reserve, so a file accepted in one format can be
// written in the other and trained on.
//
// Readers throw LabelFileError naming file:line and the field (its type when it is the wrong
// one; ill-formed UTF-8 names the field or column that holds it, formats/json_fields.hpp).  A plan_id may appear only once per file and is never empty; task names are never empty
// and, when the caller passes the domain's tasks, must be among them ("START" is also allowed
// in entry 0's current label).  Lines (CSV rows) are at most 16 MiB and JSON at most 64 levels
// deep, so a hostile file cannot make the reader allocate or recurse without bound.
#include <filesystem>
#include <iosfwd>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"

namespace explica::formats {

struct PlanLabels {
  std::string plan_id;
  std::vector<StepLabel> labels;  // entry 0 is a_0
  friend bool operator==(const PlanLabels& a, const PlanLabels& b) {
    if (a.plan_id != b.plan_id || a.labels.size() != b.labels.size()) return false;
    for (std::size_t i = 0; i < a.labels.size(); ++i)
      if (a.labels[i].current != b.labels[i].current || a.labels[i].next != b.labels[i].next) return false;
    return true;
  }
};

enum class LabelFileFormat { json_lines, csv };

class LabelFileError : public std::runtime_error {
 public:
  LabelFileError(const std::string& source, std::size_t line, const std::string& message)
      : std::runtime_error(source + ":" + std::to_string(line) + ": " + message) {}
  // A file that could not be opened: "FILE: reason" (formats/text_file.hpp's message).
  explicit LabelFileError(const std::string& message) : std::runtime_error(message) {}
};

// "jsonl"/"json" or "csv"; throws std::invalid_argument otherwise.
LabelFileFormat label_file_format_named(std::string_view name);
// From the extension: .csv is CSV, anything else JSON Lines.
LabelFileFormat label_file_format_of(const std::filesystem::path& path);

// `source_name` names the stream in error messages (a file path, "<stdin>").  `tasks`, when
// given, is the set of task names a label may use.
std::vector<PlanLabels> read_label_json_lines(std::istream& in, const std::string& source_name,
                                              const std::set<std::string>* tasks = nullptr);
std::vector<PlanLabels> read_label_csv(std::istream& in, const std::string& source_name,
                                       const std::set<std::string>* tasks = nullptr);
std::vector<PlanLabels> read_labels(std::istream& in, LabelFileFormat format, const std::string& source_name,
                                    const std::set<std::string>* tasks = nullptr);
std::vector<PlanLabels> read_label_file(const std::filesystem::path& path, LabelFileFormat format,
                                        const std::set<std::string>* tasks = nullptr);
// Format from the extension.
std::vector<PlanLabels> read_label_file(const std::filesystem::path& path, const std::set<std::string>* tasks = nullptr);

// One compact JSON object per line, keys in the order plan_id, labels (current, next).
std::string label_json_line(const PlanLabels& plan);
void write_label_json_lines(std::ostream& out, const std::vector<PlanLabels>& plans);
void write_label_csv_header(std::ostream& out);
void write_label_csv_rows(std::ostream& out, const PlanLabels& plan);
void write_label_csv(std::ostream& out, const std::vector<PlanLabels>& plans);
void write_labels(std::ostream& out, const std::vector<PlanLabels>& plans, LabelFileFormat format);
// Writes to a temporary beside `path` and renames, so a failed export leaves no half file; the
// folder must exist (formats/output_files.hpp).
void write_label_file(const std::filesystem::path& path, const std::vector<PlanLabels>& plans, LabelFileFormat format);

}  // namespace explica::formats
