#include "formats/label_files.hpp"

#include <charconv>
#include <fstream>
#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

#include "formats/bounded_text.hpp"
#include "formats/json_fields.hpp"
#include "formats/output_files.hpp"

namespace explica::formats {
namespace {

// A label line holds one plan: a few bytes a step, so even 100,000-step plans stay far below.
constexpr std::size_t kMaxLabelLineBytes = 16u << 20;
// One plan is {plan_id, labels: [{current: [..], next: [..]}]}: depth 4; tools' extra keys get room.
constexpr std::size_t kMaxLabelJsonDepth = 64;

using OrderedJson = nlohmann::ordered_json;

// What a label reader accepts beyond the format itself.
struct LabelRules {
  const std::set<std::string>* tasks = nullptr;  // the domain's task names; nullptr: any
};

void check_task(const std::string& task, const LabelRules& rules, bool start_allowed, const std::string& source,
                std::size_t line, const std::string& where) {
  if (task.empty()) throw LabelFileError(source, line, where + " holds an empty task name");
  if (task == "-" || task.find_first_of("+>|") != std::string::npos)
    throw LabelFileError(source, line, where + ": task name '" + task +
                                           "' is '-' or contains '+', '>' or '|' (reserved: the CRF writes the set "
                                           "{C, O} as C+O, a (current, next) pair as C>O, ∅ as -, and CSV joins tasks "
                                           "with '|')");
  if (!rules.tasks || rules.tasks->count(task) || (start_allowed && task == "START")) return;
  std::string known;
  for (const auto& t : *rules.tasks) known += (known.empty() ? "" : ", ") + t;
  throw LabelFileError(source, line, where + ": task '" + task + "' is not one of the domain's tasks (" + known + ")");
}

std::vector<std::string> json_label(const nlohmann::json& value, const LabelRules& rules, bool start_allowed,
                                    const std::string& source, std::size_t line, const std::string& where) {
  if (!value.is_array())
    throw LabelFileError(source, line, where + " must be a list of task names, found " + std::string(value.type_name()));
  std::vector<std::string> label;
  for (std::size_t k = 0; k < value.size(); ++k) {
    const auto& task = value[k];
    const std::string at = where + "[" + std::to_string(k) + "]";
    if (!task.is_string())
      throw LabelFileError(source, line, at + " must be a task name (a string), found " + std::string(task.type_name()));
    check_task(task.get_ref<const std::string&>(), rules, start_allowed, source, line, at);
    label.push_back(task.get<std::string>());
  }
  return label;
}

void check_unique(std::set<std::string>& seen, const std::string& plan_id, const std::string& source, std::size_t line) {
  if (!seen.insert(plan_id).second) throw LabelFileError(source, line, "plan_id '" + plan_id + "' appears twice");
}

// One CSV record (it may span lines inside quotes).  False at the end of input.
bool read_csv_record(std::istream& in, std::vector<std::string>& fields, std::size_t& line,
                     const std::string& source) {
  fields.clear();
  std::size_t record_bytes = 0;
  int c = in.peek();
  if (c == std::char_traits<char>::eof()) return false;
  ++line;
  const std::size_t start_line = line;
  std::string field;
  bool quoted = false, field_was_quoted = false;
  while (true) {
    c = in.get();
    if (c == std::char_traits<char>::eof()) {
      if (quoted) throw LabelFileError(source, start_line, "unterminated quoted field");
      break;
    }
    const char ch = static_cast<char>(c);
    if (++record_bytes > kMaxLabelLineBytes)
      throw LabelFileError(source, start_line, "row longer than " + std::to_string(kMaxLabelLineBytes >> 20) + " MiB");
    if (quoted) {
      if (ch == '"') {
        if (in.peek() == '"') {
          field += '"';
          in.get();
        } else {
          quoted = false;
        }
      } else {
        if (ch == '\n') ++line;
        field += ch;
      }
    } else if (ch == '"') {
      if (!field.empty() || field_was_quoted) throw LabelFileError(source, line, "quote inside an unquoted field");
      quoted = field_was_quoted = true;
    } else if (ch == ',') {
      fields.push_back(std::move(field));
      field.clear();
      field_was_quoted = false;
    } else if (ch == '\n') {
      break;
    } else if (ch == '\r' && in.peek() == '\n') {
      // CRLF from spreadsheets: the '\n' ends the record next round.
    } else {
      if (field_was_quoted) throw LabelFileError(source, line, "text after a closing quote");
      field += ch;
    }
  }
  fields.push_back(std::move(field));
  return true;
}

std::vector<std::string> csv_label(const std::string& cell, const LabelRules& rules, bool start_allowed,
                                   const std::string& source, std::size_t line, const std::string& column) {
  std::vector<std::string> label;
  if (cell.empty()) return label;
  std::size_t begin = 0;
  while (true) {
    const std::size_t bar = cell.find('|', begin);
    std::string task = cell.substr(begin, bar == std::string::npos ? std::string::npos : bar - begin);
    if (task.empty()) throw LabelFileError(source, line, "empty task name in " + column + " label '" + cell + "'");
    check_task(task, rules, start_allowed, source, line, column);
    label.push_back(std::move(task));
    if (bar == std::string::npos) break;
    begin = bar + 1;
  }
  return label;
}

bool is_blank(const std::string& text) { return text.find_first_not_of(" \t\r") == std::string::npos; }

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char ch : text) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  return quoted + '"';
}

std::string csv_label_cell(const std::vector<std::string>& label, const std::string& plan_id) {
  std::string cell;
  for (std::size_t k = 0; k < label.size(); ++k) {
    if (label[k].empty() || label[k].find('|') != std::string::npos)
      throw std::invalid_argument("plan '" + plan_id + "': task name '" + label[k] +
                                  "' cannot be written to CSV (empty or contains '|')");
    if (k) cell += '|';
    cell += label[k];
  }
  return csv_field(cell);
}

}  // namespace

LabelFileFormat label_file_format_named(std::string_view name) {
  if (name == "jsonl" || name == "json") return LabelFileFormat::json_lines;
  if (name == "csv") return LabelFileFormat::csv;
  throw std::invalid_argument("unknown label file format '" + std::string(name) + "' (jsonl or csv)");
}

LabelFileFormat label_file_format_of(const std::filesystem::path& path) {
  return path.extension() == ".csv" ? LabelFileFormat::csv : LabelFileFormat::json_lines;
}

namespace {

std::vector<PlanLabels> read_json_lines(std::istream& in, const std::string& source, const LabelRules& rules) {
  std::vector<PlanLabels> plans;
  std::set<std::string> seen;
  std::string text;
  std::size_t line = 0;
  for (;;) {
    const LineRead got = read_bounded_line(in, text, kMaxLabelLineBytes);
    if (got == LineRead::end) break;
    ++line;
    if (got == LineRead::too_long)
      throw LabelFileError(source, line, "line longer than " + std::to_string(kMaxLabelLineBytes >> 20) + " MiB");
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (is_blank(text)) continue;
    const std::size_t deep = json_nesting_exceeds(text, kMaxLabelJsonDepth);
    if (deep != std::string_view::npos)
      throw LabelFileError(source, line, "JSON nested deeper than " + std::to_string(kMaxLabelJsonDepth) +
                                             " levels (at column " + std::to_string(deep + 1) + ")");
    nlohmann::json j;
    try {  // ill-formed UTF-8 is named by its field ("field 'labels[1].next[0]': not valid UTF-8 ...")
      j = parse_json_text(text, "", kMaxLabelJsonDepth);
    } catch (const JsonFieldError& e) {  // parse_error, and out_of_range for 777E977
      throw LabelFileError(source, line, e.what());
    }
    if (!j.is_object())
      throw LabelFileError(source, line, "expected one JSON object per line, found " + std::string(j.type_name()));
    const auto id = j.find("plan_id");
    if (id == j.end()) throw LabelFileError(source, line, "missing field 'plan_id'");
    if (!id->is_string())
      throw LabelFileError(source, line, "field 'plan_id' must be a string, found " + std::string(id->type_name()));
    if (id->get_ref<const std::string&>().empty()) throw LabelFileError(source, line, "field 'plan_id' is empty");
    const auto steps = j.find("labels");
    if (steps == j.end()) throw LabelFileError(source, line, "missing field 'labels'");
    if (!steps->is_array())
      throw LabelFileError(source, line, "field 'labels' must be a list, found " + std::string(steps->type_name()));
    if (steps->empty()) throw LabelFileError(source, line, "'labels' is empty (entry 0, a_0, is required)");
    PlanLabels plan;
    plan.plan_id = id->get<std::string>();
    check_unique(seen, plan.plan_id, source, line);
    for (std::size_t i = 0; i < steps->size(); ++i) {
      const auto& entry = (*steps)[i];
      const std::string where = "labels[" + std::to_string(i) + "]";
      if (!entry.is_object())
        throw LabelFileError(source, line,
                             where + " must be an object {current, next}, found " + std::string(entry.type_name()));
      const auto current = entry.find("current");
      const auto next = entry.find("next");
      if (current == entry.end() || next == entry.end())
        throw LabelFileError(source, line, where + " needs both 'current' and 'next'");
      plan.labels.push_back({json_label(*current, rules, i == 0, source, line, where + ".current"),
                             json_label(*next, rules, false, source, line, where + ".next")});
    }
    plans.push_back(std::move(plan));
  }
  if (in.bad()) throw LabelFileError(source, line, "read error");
  return plans;
}

std::vector<PlanLabels> read_csv(std::istream& in, const std::string& source, const LabelRules& rules) {
  std::vector<PlanLabels> plans;
  std::set<std::string> seen;
  std::vector<std::string> fields;
  std::size_t line = 0;
  if (!read_csv_record(in, fields, line, source)) return plans;
  if (fields != std::vector<std::string>{"plan_id", "step", "current", "next"})
    throw LabelFileError(source, line, "expected the header row plan_id,step,current,next");
  while (true) {
    const std::size_t record_line = line + 1;
    if (!read_csv_record(in, fields, line, source)) break;
    if (fields.size() == 1 && is_blank(fields[0])) continue;
    if (fields.size() != 4)
      throw LabelFileError(source, record_line, "expected 4 fields, found " + std::to_string(fields.size()));
    // Labels go to JSON (export, the record files' JSON views), which holds only UTF-8.
    static const char* const kColumns[] = {"plan_id", "step", "current", "next"};
    for (std::size_t k = 0; k < 4; ++k)
      if (const std::size_t bad = first_invalid_utf8(fields[k]); bad != std::string::npos)
        throw LabelFileError(source, record_line, std::string("column ") + kColumns[k] + ": not valid UTF-8 (byte " +
                                                      std::to_string(bad) + " of the field)");
    std::size_t step = 0;
    const auto [end, error] = std::from_chars(fields[1].data(), fields[1].data() + fields[1].size(), step);
    if (fields[1].empty() || error != std::errc() || end != fields[1].data() + fields[1].size())
      throw LabelFileError(source, record_line, "step '" + fields[1] + "' is not a whole number >= 0");
    if (fields[0].empty()) throw LabelFileError(source, record_line, "plan_id is empty");
    if (plans.empty() || plans.back().plan_id != fields[0]) {
      if (step != 0) throw LabelFileError(source, record_line, "a plan's first row must be step 0");
      check_unique(seen, fields[0], source, record_line);
      plans.push_back(PlanLabels{fields[0], {}});
    } else if (step != plans.back().labels.size()) {
      throw LabelFileError(source, record_line, "step " + fields[1] + " out of order (expected " +
                                                    std::to_string(plans.back().labels.size()) + ")");
    }
    plans.back().labels.push_back({csv_label(fields[2], rules, step == 0, source, record_line, "current"),
                                   csv_label(fields[3], rules, false, source, record_line, "next")});
  }
  if (in.bad()) throw LabelFileError(source, line, "read error");
  return plans;
}

LabelRules rules_for(const std::set<std::string>* tasks) { return LabelRules{tasks}; }

}  // namespace

std::vector<PlanLabels> read_label_json_lines(std::istream& in, const std::string& source,
                                              const std::set<std::string>* tasks) {
  return read_json_lines(in, source, rules_for(tasks));
}

std::vector<PlanLabels> read_label_csv(std::istream& in, const std::string& source, const std::set<std::string>* tasks) {
  return read_csv(in, source, rules_for(tasks));
}

std::vector<PlanLabels> read_labels(std::istream& in, LabelFileFormat format, const std::string& source,
                                    const std::set<std::string>* tasks) {
  return format == LabelFileFormat::csv ? read_label_csv(in, source, tasks) : read_label_json_lines(in, source, tasks);
}

std::vector<PlanLabels> read_label_file(const std::filesystem::path& path, LabelFileFormat format,
                                        const std::set<std::string>* tasks) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw LabelFileError(path.string(), 0, "is a folder, not a label file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LabelFileError(path.string(), 0, "cannot open for reading");
  return read_labels(in, format, path.string(), tasks);
}

std::vector<PlanLabels> read_label_file(const std::filesystem::path& path, const std::set<std::string>* tasks) {
  return read_label_file(path, label_file_format_of(path), tasks);
}

std::string label_json_line(const PlanLabels& plan) {
  OrderedJson j;
  j["plan_id"] = plan.plan_id;
  OrderedJson steps = OrderedJson::array();
  for (const auto& label : plan.labels) {
    OrderedJson step;
    step["current"] = label.current;
    step["next"] = label.next;
    steps.push_back(std::move(step));
  }
  j["labels"] = std::move(steps);
  return j.dump();
}

void write_label_json_lines(std::ostream& out, const std::vector<PlanLabels>& plans) {
  for (const auto& plan : plans) out << label_json_line(plan) << '\n';
}

void write_label_csv_header(std::ostream& out) { out << "plan_id,step,current,next\n"; }

void write_label_csv_rows(std::ostream& out, const PlanLabels& plan) {
  for (std::size_t i = 0; i < plan.labels.size(); ++i)
    out << csv_field(plan.plan_id) << ',' << i << ',' << csv_label_cell(plan.labels[i].current, plan.plan_id) << ','
        << csv_label_cell(plan.labels[i].next, plan.plan_id) << '\n';
}

void write_label_csv(std::ostream& out, const std::vector<PlanLabels>& plans) {
  write_label_csv_header(out);
  for (const auto& plan : plans) write_label_csv_rows(out, plan);
}

void write_labels(std::ostream& out, const std::vector<PlanLabels>& plans, LabelFileFormat format) {
  if (format == LabelFileFormat::csv) write_label_csv(out, plans);
  else write_label_json_lines(out, plans);
}

void write_label_file(const std::filesystem::path& path, const std::vector<PlanLabels>& plans, LabelFileFormat format) {
  std::ostringstream text;
  write_labels(text, plans, format);
  replace_file(path, text.str());
}

}  // namespace explica::formats
