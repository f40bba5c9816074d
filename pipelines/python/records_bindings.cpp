// Records from Python: explica.read (records as dicts, the code path of `explica records cat`),
// explica.header (`explica records stat --json`), the column builder behind
// explica.to_dataframe, and RecordWriter for Problem, Plan and LabeledPlan records made in Python.
#include <pybind11/stl.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "formats/record_file_stream.hpp"
#include "formats/record_registry.hpp"
#include "formats/records.hpp"
#include "pipelines/python/bindings.hpp"
#include "pipelines/python/python_arguments.hpp"
#include "pipelines/python/python_json.hpp"
#include "pipelines/runner/lineage.hpp"

namespace explica::python {
namespace {

// explica.read(path): iterates the records of one file as dicts.  The file is checked as `records
// cat` checks it; a defect raises RecordFileError with the CLI's message when the reader reaches it.
class RecordIterator {
 public:
  explicit RecordIterator(const std::string& path)
      : reader_(std::make_unique<formats::RecordFileReader>(path)),
        records_(std::make_unique<formats::JsonRecordReader>(*reader_)) {}
  py::object next() {
    if (!records_) throw py::stop_iteration();
    formats::Json json;
    bool more = false;
    {
      py::gil_scoped_release release;
      more = records_->next(json);
    }
    if (!more) {
      records_.reset();
      reader_.reset();
      throw py::stop_iteration();
    }
    return to_python(json);
  }
  std::string record_type() const { return reader_ ? reader_->header().record_type : std::string(); }

 private:
  std::unique_ptr<formats::RecordFileReader> reader_;
  std::unique_ptr<formats::JsonRecordReader> records_;
};

// The columns of explica.to_dataframe (documented in docs/python.md and explica/__init__.py).
// per = "record": one row per record, nested objects flattened to "a.b" columns (what
// pandas.json_normalize makes of `records cat`), arrays kept as lists.
// per = "action": one row per action; the record's non-array columns repeat on each row, then
// step (0 is a_0, START), action (the step's ground action where the record has them; None for
// a_0), current and next (a label set as its tasks sorted and joined by '+', '' for ∅).
struct Columns {
  std::vector<std::string> names;
  std::vector<py::list> values;
  std::unordered_map<std::string, std::size_t> index;
  std::size_t at(const std::string& name) {
    auto it = index.find(name);
    if (it == index.end()) {
      it = index.emplace(name, names.size()).first;
      names.push_back(name);
      values.emplace_back();
    }
    return it->second;
  }
  py::list& column(const std::string& name) { return values[at(name)]; }
};

void flatten(const formats::Json& object, const std::string& prefix, std::vector<std::pair<std::string, const formats::Json*>>& out) {
  for (const auto& [key, value] : object.items()) {
    if (value.is_object())
      flatten(value, prefix + key + ".", out);
    else
      out.emplace_back(prefix + key, &value);
  }
}

py::object label_text(const formats::Json& set) {
  std::vector<std::string> tasks;
  for (const auto& t : set) tasks.push_back(t.get<std::string>());
  std::sort(tasks.begin(), tasks.end());
  std::string text;
  for (const auto& t : tasks) text += (text.empty() ? "" : "+") + t;
  return py::str(text);
}

// Where a record type keeps its per-action arrays.
struct ActionArrays {
  const char* labels = nullptr;   // array of StepLabel, entry 0 for a_0
  const char* actions = nullptr;  // array of ground actions a_1..a_N
};

std::optional<ActionArrays> action_arrays(const std::string& type) {
  if (type == "LabeledPlan") return ActionArrays{"/labels", "/plan/actions"};
  if (type == "Score") return ActionArrays{"/predicted", nullptr};
  if (type == "Plan") return ActionArrays{nullptr, "/actions"};
  return std::nullopt;
}

py::tuple columns(const std::string& path, const std::string& per) {
  if (per != "record" && per != "action") throw py::value_error("per must be 'record' or 'action', not '" + per + "'");
  formats::RecordFileReader reader(path);
  formats::JsonRecordReader records(reader);
  const std::string type = reader.header().record_type;
  std::optional<ActionArrays> arrays;
  if (per == "action") {
    arrays = action_arrays(type);
    if (!arrays) throw py::value_error("per='action' reads LabeledPlan, Score and Plan records, not " + type);
  }
  Columns c;
  formats::Json json;
  std::vector<std::pair<std::string, const formats::Json*>> fields;
  std::vector<std::pair<std::size_t, py::object>> row;
  while (true) {
    bool more = false;
    {
      py::gil_scoped_release release;
      more = records.next(json);
    }
    if (!more) break;
    fields.clear();
    flatten(json, "", fields);
    if (!arrays) {
      for (const auto& [name, value] : fields) c.column(name).append(to_python(*value));
      continue;
    }
    row.clear();
    for (const auto& [name, value] : fields)
      if (!value->is_array()) row.emplace_back(c.at(name), to_python(*value));
    const formats::Json* labels = arrays->labels ? &json.at(formats::Json::json_pointer(arrays->labels)) : nullptr;
    const formats::Json* actions = arrays->actions ? &json.at(formats::Json::json_pointer(arrays->actions)) : nullptr;
    // Plans without labels have the rows a_1..a_N; labeled ones a_0..a_N.
    const std::size_t first = labels ? 0 : 1;
    const std::size_t last = labels ? labels->size() : actions->size() + 1;
    for (std::size_t i = first; i < last; ++i) {
      for (const auto& [column, value] : row) c.values[column].append(value);
      c.column("step").append(py::int_(i));
      if (actions) c.column("action").append(i >= 1 && i <= actions->size() ? py::object(py::str((*actions)[i - 1].get<std::string>())) : py::object(py::none()));
      if (labels) {
        c.column("current").append(label_text((*labels)[i].at("current")));
        c.column("next").append(label_text((*labels)[i].at("next")));
      }
    }
  }
  py::dict out;
  for (std::size_t i = 0; i < c.names.size(); ++i) out[py::str(c.names[i])] = c.values[i];
  return py::make_tuple(type, out);
}

// Unknown fields are refused: a typo ("plan_idd") would otherwise vanish silently, since the
// decoder keeps defaults for absent fields and ignores others.
void check_known_fields(const formats::Json& given, const formats::Json& decoded, const std::string& where) {
  if (given.is_object() && decoded.is_object()) {
    for (const auto& [key, value] : given.items()) {
      const auto it = decoded.find(key);
      const std::string place = where.empty() ? key : where + "." + key;
      if (it == decoded.end()) throw py::value_error("unknown field '" + place + "'");
      check_known_fields(value, *it, place);
    }
  } else if (given.is_array() && decoded.is_array()) {
    for (std::size_t i = 0; i < given.size() && i < decoded.size(); ++i)
      check_known_fields(given[i], decoded[i], where + "[" + std::to_string(i) + "]");
  }
}

// RecordWriter(path, record_type, parameters=None): records as dicts (the field names of `records
// cat`; absent fields keep their defaults), written atomically by the writer every stage uses.
class RecordWriter {
 public:
  RecordWriter(const std::string& path, const std::string& type, const py::object& parameters) : type_(type) {
    formats::Json header_parameters = {{"source", "python"}};
    if (!parameters.is_none()) {
      const auto given = from_python(parameters, "parameters");
      if (!given.is_object()) throw py::value_error("parameters must be a dict");
      for (const auto& [k, v] : given.items()) header_parameters[k] = v;
    }
    // Canonical JSON (sorted keys), as the runner stamps its headers.
    const std::string text = nlohmann::json(header_parameters).dump();
    if (type == "Problem") {
      open<formats::Problem>(path, text);
    } else if (type == "Plan") {
      open<formats::Plan>(path, text);
    } else if (type == "LabeledPlan") {
      open<formats::LabeledPlan>(path, text);
    } else {
      throw py::value_error("RecordWriter writes Problem, Plan and LabeledPlan records, not '" + type + "'");
    }
  }

  void append(const py::handle& record) {
    if (!writer_) throw py::value_error("the writer is closed");
    const auto json = from_python(record, "record");
    if (!json.is_object()) wrong_type(argument_name("RecordWriter.append", "record"), "a dict", record);
    try {
      writer_->append(encode_(json));
    } catch (const formats::DecodeError& e) {
      throw py::value_error("record " + std::to_string(writer_->records_written()) + ": " + e.what());
    } catch (const py::value_error& e) {
      throw py::value_error("record " + std::to_string(writer_->records_written()) + " (" + type_ + "): " + e.what());
    }
  }

  py::object close() {
    if (!writer_) return py::none();
    const auto footer = writer_->commit();
    writer_.reset();
    py::dict out;
    out["record_count"] = footer.record_count;
    out["content_hash"] = footer.content_hash;
    return out;
  }
  void abandon() {
    if (writer_) writer_->abandon();
    writer_.reset();
  }

 private:
  template <class R>
  void open(const std::string& path, const std::string& parameters) {
    writer_ = std::make_unique<formats::RecordFileWriter>(path, formats::header_for<R>(parameters));
    encode_ = [buffer = std::string()](const formats::Json& json) mutable -> std::string {
      const R record = formats::from_json<R>(json);
      check_known_fields(json, formats::to_json(record), "");
      formats::encode_record(record, buffer);
      return buffer;
    };
  }
  std::string type_;
  std::unique_ptr<formats::RecordFileWriter> writer_;
  std::function<std::string(const formats::Json&)> encode_;
};

}  // namespace

void add_records(py::module_& m) {
  py::class_<RecordIterator>(m, "RecordIterator", "The records of one file as dicts, in file order")
      .def("__iter__", [](RecordIterator& self) -> RecordIterator& { return self; })
      .def("__next__", &RecordIterator::next)
      .def_property_readonly("record_type", &RecordIterator::record_type);
  m.def("read", [](const py::object& path) { return RecordIterator(path_argument(path, argument_name("read", "path"))); },
        py::arg("path"),
        "Iterates the records of a record file as dicts with the field names of `explica records cat`; "
        "a damaged file raises RecordFileError with the CLI's message (frame, file offset, record).");
  m.def("header", [](const py::object& path) { return to_python(pipelines::versioning::describe_record_file(path_argument(path, argument_name("header", "path")))); },
        py::arg("path"),
        "The header and end marker as a dict, as `explica records stat --json` prints them: record type, schema "
        "version and hash, writer, record count, content hash, parameters and, for a pipeline's output, made_by.");
  m.def("_columns", [](const py::object& path, const py::object& per) {
          return columns(path_argument(path, argument_name("to_dataframe", "path")),
                         text_argument(per, argument_name("to_dataframe", "per")));
        },
        py::arg("path"), py::arg("per") = "record");
  py::class_<RecordWriter>(m, "RecordWriter",
                           "Writes Problem, Plan or LabeledPlan records (dicts with the fields of `records cat`) to "
                           "a record file, atomically: the file exists, complete, once close() returned.")
      .def(py::init([](const py::object& path, const py::object& type, const py::object& parameters) {
             if (!parameters.is_none() && !py::isinstance<py::dict>(parameters))
               wrong_type(argument_name("RecordWriter", "parameters"), "a dict", parameters);
             return std::make_unique<RecordWriter>(path_argument(path, argument_name("RecordWriter", "path")),
                                                   text_argument(type, argument_name("RecordWriter", "record_type")),
                                                   parameters);
           }),
           py::arg("path"), py::arg("record_type"), py::arg("parameters") = py::none())
      .def("append", &RecordWriter::append, py::arg("record"))
      .def("extend", [](RecordWriter& w, const py::object& records) {
        if (py::isinstance<py::str>(records) || py::isinstance<py::dict>(records) || !py::isinstance<py::iterable>(records))
          wrong_type(argument_name("RecordWriter.extend", "records"), "an iterable of record dicts", records);
        for (const auto& r : records) w.append(r);
      })
      .def("close", &RecordWriter::close, "Commits the file; returns record_count and content_hash")
      .def("abandon", &RecordWriter::abandon, "Removes the unfinished file; the target is left as it was")
      .def("__enter__", [](RecordWriter& w) -> RecordWriter& { return w; })
      .def("__exit__", [](RecordWriter& w, const py::object& type, const py::object&, const py::object&) {
        if (type.is_none())
          w.close();
        else
          w.abandon();
        return false;
      });
}

}  // namespace explica::python
