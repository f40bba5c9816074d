#include "formats/label_files.hpp"

#include <fstream>
#include <istream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

namespace explica::formats {
namespace {

using OrderedJson = nlohmann::ordered_json;

std::vector<std::string> json_label(const nlohmann::json& value, const std::string& source, std::size_t line,
                                    const std::string& where) {
  if (!value.is_array()) throw LabelFileError(source, line, where + " must be a list of task names");
  std::vector<std::string> label;
  for (const auto& task : value) {
    if (!task.is_string()) throw LabelFileError(source, line, where + " holds a non-string task");
    if (task.get_ref<const std::string&>().empty()) throw LabelFileError(source, line, where + " holds an empty task name");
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

std::vector<std::string> csv_label(const std::string& cell, const std::string& source, std::size_t line) {
  std::vector<std::string> label;
  if (cell.empty()) return label;
  std::size_t begin = 0;
  while (true) {
    const std::size_t bar = cell.find('|', begin);
    std::string task = cell.substr(begin, bar == std::string::npos ? std::string::npos : bar - begin);
    if (task.empty()) throw LabelFileError(source, line, "empty task name in label '" + cell + "'");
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

std::vector<PlanLabels> read_label_json_lines(std::istream& in, const std::string& source) {
  std::vector<PlanLabels> plans;
  std::set<std::string> seen;
  std::string text;
  std::size_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (is_blank(text)) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
      throw LabelFileError(source, line, std::string("not JSON: ") + e.what());
    }
    if (!j.is_object()) throw LabelFileError(source, line, "expected one JSON object per line");
    const auto id = j.find("plan_id");
    if (id == j.end() || !id->is_string()) throw LabelFileError(source, line, "missing string field 'plan_id'");
    const auto steps = j.find("labels");
    if (steps == j.end() || !steps->is_array()) throw LabelFileError(source, line, "missing list field 'labels'");
    if (steps->empty()) throw LabelFileError(source, line, "'labels' is empty (entry 0, a_0, is required)");
    PlanLabels plan;
    plan.plan_id = id->get<std::string>();
    check_unique(seen, plan.plan_id, source, line);
    for (std::size_t i = 0; i < steps->size(); ++i) {
      const auto& entry = (*steps)[i];
      const std::string where = "labels[" + std::to_string(i) + "]";
      if (!entry.is_object()) throw LabelFileError(source, line, where + " must be an object {current, next}");
      const auto current = entry.find("current");
      const auto next = entry.find("next");
      if (current == entry.end() || next == entry.end())
        throw LabelFileError(source, line, where + " needs both 'current' and 'next'");
      plan.labels.push_back({json_label(*current, source, line, where + ".current"),
                             json_label(*next, source, line, where + ".next")});
    }
    plans.push_back(std::move(plan));
  }
  return plans;
}

std::vector<PlanLabels> read_label_csv(std::istream& in, const std::string& source) {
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
    std::size_t step = 0;
    try {
      std::size_t used = 0;
      step = std::stoul(fields[1], &used);
      if (used != fields[1].size()) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw LabelFileError(source, record_line, "step '" + fields[1] + "' is not a number");
    }
    if (plans.empty() || plans.back().plan_id != fields[0]) {
      if (step != 0) throw LabelFileError(source, record_line, "a plan's first row must be step 0");
      check_unique(seen, fields[0], source, record_line);
      plans.push_back(PlanLabels{fields[0], {}});
    } else if (step != plans.back().labels.size()) {
      throw LabelFileError(source, record_line, "step " + fields[1] + " out of order (expected " +
                                                    std::to_string(plans.back().labels.size()) + ")");
    }
    plans.back().labels.push_back({csv_label(fields[2], source, record_line), csv_label(fields[3], source, record_line)});
  }
  return plans;
}

std::vector<PlanLabels> read_labels(std::istream& in, LabelFileFormat format, const std::string& source) {
  return format == LabelFileFormat::csv ? read_label_csv(in, source) : read_label_json_lines(in, source);
}

std::vector<PlanLabels> read_label_file(const std::filesystem::path& path, LabelFileFormat format) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LabelFileError(path.string(), 0, "cannot open for reading");
  return read_labels(in, format, path.string());
}

std::vector<PlanLabels> read_label_file(const std::filesystem::path& path) {
  return read_label_file(path, label_file_format_of(path));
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
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw LabelFileError(temporary.string(), 0, "cannot open for writing");
    write_labels(out, plans, format);
    out.flush();
    if (!out) throw LabelFileError(temporary.string(), 0, "write failed");
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace explica::formats
