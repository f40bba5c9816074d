// The CRF's compiled core for Python, on the code of `explica train` and `explica tag`.  The
// python-crfsuite API (Trainer, Tagger, logparser, callbacks) is Python around it, in
// pipelines/python/explica/_crf.py; explica.pycrfsuite and explica.sklearn_crfsuite build on that.
//   _Trainer       the data set being appended, the options (CRFsuite's names, checked by the
//                  train stage's table), train() with the GIL released, progress to a callback
//   ItemSequence   items parsed once (python-crfsuite's spellings, below)
//   _Model         a loaded CrfModel file (immutable, shared by any number of threads)
//   _Sequence      one sequence encoded for a _Model: tag, marginals, probability
// Items follow python-crfsuite's ItemSequence: {"w": 1.0} a weighted attribute, {"w": True} 1.0,
// {"w": "foo"} the attribute "w:foo" with value 1, {"p": {"a": 2.0}} "p:a" with 2.0,
// {"p": ["a"]} "p:a" with 1, ["a", "b"] binary attributes; and (explica's extensions) pairs
// [("a", 2.0)] or Attribute objects, which keep repeated names and their order as a
// FeatureSequence record's items do.
//
// Threads (issue 35, item 3): a _Model and an ItemSequence never change once made, and a
// _Sequence's lazily computed marginals are guarded, so all three may be shared by threads that
// call them with the GIL released.  A _Trainer is not shareable while it trains: every call
// from another thread during train() raises RuntimeError instead of racing its data.
#include <fmt/core.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/model.hpp"
#include "crf/model_file.hpp"
#include "crf/trainer.hpp"
#include "crf/training_algorithm.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/python/bindings.hpp"
#include "pipelines/python/python_arguments.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"

namespace explica::python {
namespace {

struct Item {
  std::vector<std::string> names;
  std::vector<double> values;
  std::vector<crf::NamedAttribute> named() const {
    std::vector<crf::NamedAttribute> out;
    out.reserve(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) out.push_back({names[i], values[i]});
    return out;
  }
};

bool is_attribute_object(const py::handle& v) { return py::hasattr(v, "attr") && py::hasattr(v, "value"); }

std::string key_text(const py::handle& key, const std::string& where) {
  if (py::isinstance<py::str>(key) || py::isinstance<py::bytes>(key)) return text_argument(key, where);
  throw py::type_error(where + ": an attribute name must be a str, not " + type_name(key));
}

double attribute_value(const py::handle& v, const std::string& where) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? 1.0 : 0.0;
  if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v) || (py::hasattr(v, "__float__") && !py::isinstance<py::str>(v))) {
    const double x = py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v) ? PyFloat_AsDouble(v.ptr())
                                                                                   : v.attr("__float__")().cast<double>();
    if (PyErr_Occurred()) {
      PyErr_Clear();
      throw py::value_error(where + " is too large for a double");
    }
    if (!std::isfinite(x)) throw py::value_error(where + " must be finite, not " + std::string(py::repr(v)));
    return x;
  }
  throw py::type_error(where + " must be a number, a bool, a str, or a dict, list or set of attributes, not " +
                       type_name(v));
}

void add_attributes(const py::handle& value, const std::string& prefix, Item& item, const std::string& where) {
  if (py::isinstance<py::dict>(value)) {
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(value)) {
      const std::string key = prefix + key_text(k, where);
      const std::string here = where + ", attribute '" + key + "'";
      if (py::isinstance<py::str>(v) || py::isinstance<py::bytes>(v)) {
        item.names.push_back(key + ":" + text_argument(v, here));  // python-crfsuite's spelling
        item.values.push_back(1.0);
      } else if (py::isinstance<py::dict>(v) || py::isinstance<py::list>(v) || py::isinstance<py::set>(v) ||
                 py::isinstance<py::tuple>(v) || py::isinstance<py::frozenset>(v)) {
        add_attributes(v, key + ":", item, where);
      } else {
        item.names.push_back(key);
        item.values.push_back(attribute_value(v, here));
      }
    }
    return;
  }
  if (py::isinstance<py::str>(value) || py::isinstance<py::bytes>(value) || !py::isinstance<py::iterable>(value))
    throw py::type_error(where + " must be a dict of attributes or a list of attribute names, not " + type_name(value));
  for (const auto& element : value) {
    if (py::isinstance<py::str>(element) || py::isinstance<py::bytes>(element)) {
      item.names.push_back(prefix + key_text(element, where));
      item.values.push_back(1.0);
    } else if (py::isinstance<py::tuple>(element) && py::len(element) == 2) {  // (name, value)
      const auto pair = py::reinterpret_borrow<py::tuple>(element);
      const std::string key = prefix + key_text(pair[0], where);
      item.names.push_back(key);
      item.values.push_back(attribute_value(pair[1], where + ", attribute '" + key + "'"));
    } else if (is_attribute_object(element)) {
      const std::string key = prefix + key_text(element.attr("attr"), where);
      item.names.push_back(key);
      item.values.push_back(attribute_value(element.attr("value"), where + ", attribute '" + key + "'"));
    } else {
      throw py::type_error(where + ": an attribute must be a str, a (name, value) pair or an Attribute, not " +
                           type_name(element));
    }
  }
}

class ItemSequence {
 public:
  std::vector<Item> items;
  static std::shared_ptr<const ItemSequence> parse(const py::handle& xseq, const char* function);
  py::list as_dicts() const {
    py::list out;
    for (const auto& item : items) {
      py::dict d;
      for (std::size_t i = 0; i < item.names.size(); ++i) d[py::str(item.names[i])] = item.values[i];
      out.append(d);
    }
    return out;
  }
};

std::shared_ptr<const ItemSequence> ItemSequence::parse(const py::handle& xseq, const char* function) {
  if (py::isinstance<ItemSequence>(xseq)) return xseq.cast<std::shared_ptr<const ItemSequence>>();
  const std::string where = argument_name(function, "xseq");
  if (py::isinstance<py::str>(xseq) || py::isinstance<py::bytes>(xseq) || py::isinstance<py::dict>(xseq) ||
      !py::isinstance<py::iterable>(xseq))
    wrong_type(where, "a list of items (attribute dicts or lists) or an ItemSequence", xseq);
  auto out = std::make_shared<ItemSequence>();
  std::size_t t = 0;
  for (const auto& x : xseq) {
    Item item;
    add_attributes(x, "", item, where + ", item " + std::to_string(t++));
    out->items.push_back(std::move(item));
  }
  return out;
}

// Options a Python value may give: bool as 0/1, numbers as `explica train -p` reads them.
std::string option_text(const py::handle& value, const std::string& where) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "1" : "0";
  if (py::isinstance<py::int_>(value)) return py::str(value);
  if (py::isinstance<py::float_>(value)) return py::repr(value);
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__index__")) return py::str(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr())));
  if (py::hasattr(value, "__float__")) return py::repr(value.attr("__float__")());
  wrong_type(where, "a number, a bool or a str", value);
}

// CRFsuite's help texts of the feature options (python-crfsuite's Trainer.help).
const char* feature_help(const std::string& name) {
  if (name == "feature.minfreq") return "The minimum frequency of features.";
  if (name == "feature.possible_states") return "Force to generate possible state features.";
  if (name == "feature.possible_transitions") return "Force to generate possible transition features.";
  if (name == "feature.start_end") return "START -> label and label -> END transition features (explica's).";
  if (name == "threads") return "Worker threads of lbfgs and newton (explica's; the models are the same bytes).";
  return nullptr;
}

bool is_switch(const std::string& name) {
  return name == "feature.possible_states" || name == "feature.possible_transitions" || name == "feature.start_end" ||
         name == "error_sensitive" || name == "averaging";
}

class Trainer {
 public:
  // crfsuite_features: CRFsuite's feature set by default (no START/END, seen transitions only),
  // as python-crfsuite trains; else explica's (both on).
  Trainer(bool crfsuite_features, const py::handle& threads) {
    defaults_.threads = static_cast<unsigned>(
        integer_argument(threads, argument_name("Trainer", "threads"), 0, crf::kMaxTrainerThreads));
    if (crfsuite_features) {
      defaults_.features.all_transitions = false;
      defaults_.features.start_end_transitions = false;
    }
    options_ = defaults_;
  }

  // python-crfsuite's select: a fresh set of the algorithm's parameters.
  void select(const py::handle& algorithm, const py::handle& type) {
    not_busy("select");
    const std::string name = text_argument(algorithm, argument_name("Trainer.select", "algorithm"));
    const std::string graph = text_argument(type, argument_name("Trainer.select", "type"));
    std::string lower = name;
    for (auto& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const auto* a = crf::find_training_algorithm(lower);
    if (!a || graph != "crf1d")
      throw py::value_error(fmt::format("Bad arguments: algorithm='{}', type='{}' (algorithms: {}; type: crf1d)",
                                        name, graph, crf::training_algorithm_names()));
    options_ = defaults_;
    options_.threads = threads();
    options_.algorithm = a->name();
  }
  std::string algorithm() const { return options_.algorithm; }
  unsigned threads() const { return options_.threads; }

  void append(const py::handle& xseq, const py::handle& yseq, const py::handle& group) {
    not_busy("append");
    const auto items = ItemSequence::parse(xseq, "Trainer.append");
    const auto labels = strings_argument(yseq, argument_name("Trainer.append", "yseq"));
    std::string group_id;
    if (py::isinstance<py::int_>(group) && !py::isinstance<py::bool_>(group)) group_id = py::str(group);
    else if (py::isinstance<py::str>(group)) group_id = group.cast<std::string>();
    else wrong_type(argument_name("Trainer.append", "group"), "an int (or a str)", group);
    if (items->items.size() != labels.size())
      throw py::value_error("Trainer.append(): xseq has " + std::to_string(items->items.size()) + " items, yseq " +
                            std::to_string(labels.size()) + " labels");
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i].empty()) throw py::value_error("Trainer.append(): yseq[" + std::to_string(i) + "] is empty");
    if (data_) {  // appending after train(): go on building the same data set
      builder_ = crf::DatasetBuilder(std::move(*data_));
      data_.reset();
    }
    for (std::size_t i = 0; i < labels.size(); ++i) builder_.add_item(items->items[i].named(), labels[i]);
    builder_.end_sequence("python:" + std::to_string(sequences_++), group_id);
  }

  void set(const py::handle& name_object, const py::handle& value) {
    not_busy("set");
    const std::string name = text_argument(name_object, argument_name("Trainer.set", "name"));
    const std::string where = "Trainer.set(): the value of '" + name + "'";
    if (name == "threads") {
      options_.threads = static_cast<unsigned>(integer_argument(value, where, 0, crf::kMaxTrainerThreads));
      return;
    }
    std::string text = option_text(value, where);
    // An integer parameter given as an integral float (python-crfsuite's get() returns
    // calibration.samples as a float; CRFsuite reads it with atoi).
    if (const auto* range = crf::find_trainer_option_range(name);
        range && range->integer && py::isinstance<py::float_>(value)) {
      const double v = value.cast<double>();
      if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15) text = fmt::format("{}", static_cast<long long>(v));
    }
    crf::TrainerOptions scratch = options_;
    pipelines::set_checked_trainer_option(scratch, name, text, "Trainer option");
    options_ = std::move(scratch);
  }

  // The value as python-crfsuite returns it: bool for switches, int, float or str.
  py::object get(const py::handle& name_object) const {
    const std::string name = text_argument(name_object, argument_name("Trainer.get", "name"));
    if (name == "threads") return py::int_(options_.threads);
    std::string text;
    try {
      text = crf::trainer_option_value(options_, name);
    } catch (const std::invalid_argument&) {
      throw py::value_error("Parameter not found: " + name);
    }
    const auto* range = crf::find_trainer_option_range(name);
    if (is_switch(name)) return py::bool_(text != "0");
    if (!range) return py::str(text);
    if (name == "calibration.samples" || !range->integer) return py::float_(std::stod(text));
    return py::int_(std::stoll(text));
  }

  // CRFsuite's parameter names of the selected algorithm (python-crfsuite's params()); all:
  // explica's too (feature.start_end, shuffle_seed, threads, newton's).
  std::vector<std::string> parameters(bool all) const {
    std::vector<std::string> out = {"feature.minfreq", "feature.possible_states", "feature.possible_transitions"};
    if (all) out.push_back("feature.start_end");
    for (const auto& p : crf::find_training_algorithm(options_.algorithm)->parameters())
      if (p.crfsuite || all) out.push_back(p.name);
    if (all) out.push_back("threads");
    return out;
  }

  std::string help(const py::handle& name_object) const {
    const std::string name = text_argument(name_object, argument_name("Trainer.help", "name"));
    if (const char* h = feature_help(name)) return h;
    for (const auto& p : crf::find_training_algorithm(options_.algorithm)->parameters())
      if (name == p.name) return p.help;
    throw py::value_error("Parameter not found: " + name);
  }

  // Trains on the appended sequences (those of group `holdout` held out and scored after every
  // iteration); writes the model unless `model` is ''.  progress(dict) is called after every
  // iteration with the GIL held; an exception it raises stops training and is raised here.
  py::dict train(const py::handle& model, const py::handle& holdout_object, const py::handle& progress) {
    not_busy("train");
    const std::string path = path_argument(model, argument_name("Trainer.train", "model"));
    const auto holdout = integer_argument(holdout_object, argument_name("Trainer.train", "holdout"), -1,
                                          std::numeric_limits<int>::max());
    if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
      wrong_type(argument_name("Trainer.train", "progress"), "a callable or None", progress);
    if (!data_) data_ = std::make_unique<crf::Dataset>(builder_.finish());
    if (data_->item_count() == 0) throw cli::InputError("Trainer.train(): no items in the data: append() sequences first");
    std::vector<std::uint32_t> training;
    crf::TrainerOptions options = options_;
    const std::string held = std::to_string(holdout);
    for (std::uint32_t s = 0; s < data_->sequence_count(); ++s)
      (holdout >= 0 && data_->group_ids[s] == held ? options.holdout : training).push_back(s);
    if (training.empty())
      throw cli::InputError("Trainer.train(): every sequence is in the holdout group " + held + ": nothing to train on");
    std::unique_ptr<py::error_already_set> raised;
    const py::object callback = py::reinterpret_borrow<py::object>(progress);
    const crf::Dataset& data = *data_;
    if (!progress.is_none())
      options.on_iteration = [&](const crf::TrainingProgress& p) {
        py::gil_scoped_acquire acquire;
        try {
          callback(progress_dict(p, data));
        } catch (py::error_already_set& e) {
          raised = std::make_unique<py::error_already_set>(std::move(e));
          return false;
        }
        return true;
      };
    crf::TrainingReport report;
    crf::Model trained;
    busy_ = true;
    try {
      py::gil_scoped_release release;
      try {
        trained = crf::train(data, training, options, nullptr, &report);
      } catch (const std::invalid_argument& e) {
        throw cli::InputError(e.what());
      }
      if (!raised && !path.empty()) crf::save_model(path, trained, report.key_values(options));
    } catch (...) {
      busy_ = false;
      throw;
    }
    busy_ = false;
    if (raised) throw std::move(*raised);
    py::dict out;
    out["algorithm"] = report.algorithm;
    out["iterations"] = report.iterations;
    out["objective"] = report.objective;
    out["features"] = report.features;
    out["active_features"] = report.active_features;
    out["sequences"] = report.sequences;
    out["items"] = report.items;
    out["stop_reason"] = report.stop_reason;
    out["labels"] = trained.label_count();
    out["attributes"] = trained.attributes().size();
    out["active_attributes"] = active_attributes(trained);
    return out;
  }

  void clear() {
    not_busy("clear");
    builder_ = crf::DatasetBuilder();
    data_.reset();
    sequences_ = 0;
  }

 // Raises RuntimeError when training runs in another thread.
  void ensure_idle(const std::string& call) const { not_busy(call.c_str()); }

 private:
  void not_busy(const char* call) const {
    if (busy_)
      throw std::runtime_error(std::string("Trainer.") + call +
                            "(): this Trainer is training in another thread; a Trainer may not be shared by threads "
                            "while it trains (make one per thread)");
  }
  static std::size_t active_attributes(const crf::Model& m) {
    std::size_t n = 0;
    const auto& index = m.index();
    for (std::uint32_t a = 0; a < index.attribute_count(); ++a)
      for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p)
        if (m.weights()[p] != 0) {
          ++n;
          break;
        }
    return n;
  }
  static py::dict progress_dict(const crf::TrainingProgress& p, const crf::Dataset& data) {
    py::dict d;
    d["iteration"] = p.iteration;
    d["loss"] = p.objective;
    d["improvement"] = p.improvement;
    d["error_norm"] = p.gradient_norm;
    d["feature_norm"] = p.feature_norm;
    d["active_features"] = p.active_features;
    d["linesearch_trials"] = p.line_search_trials;
    d["linesearch_step"] = p.step;
    d["learning_rate"] = p.learning_rate;
    d["updates"] = p.updates;
    d["seconds"] = p.seconds;
    d["features"] = p.features;
    d["attributes"] = data.attributes.size();
    if (p.holdout) {
      py::list labels;
      for (const auto& l : p.holdout->labels) labels.append(py::make_tuple(l.name, l.match, l.model, l.reference));
      py::dict h;
      h["labels"] = labels;
      h["items"] = p.holdout->items;
      h["items_correct"] = p.holdout->items_correct;
      h["sequences"] = p.holdout->sequences;
      h["sequences_correct"] = p.holdout->sequences_correct;
      d["holdout"] = h;
    }
    return d;
  }

  crf::TrainerOptions defaults_;
  crf::TrainerOptions options_;
  crf::DatasetBuilder builder_;
  std::unique_ptr<crf::Dataset> data_;
  std::size_t sequences_ = 0;
  std::atomic<bool> busy_ = false;
};

struct LoadedModel {
  std::shared_ptr<const crf::Model> model;
  std::vector<formats::KeyValue> training;
  std::uintmax_t size = 0;
};

class Sequence {
 public:
  Sequence(std::shared_ptr<const crf::Model> model, crf::EncodedSequence sequence)
      : model_(std::move(model)), sequence_(std::move(sequence)) {}
  std::size_t length() const { return sequence_.length(); }

  std::vector<std::string> tag() const {
    std::vector<std::uint32_t> y;
    {
      py::gil_scoped_release release;
      model_->tag(sequence_, y);
    }
    std::vector<std::string> out;
    out.reserve(y.size());
    for (const auto id : y) out.emplace_back(model_->label_name(id));
    return out;
  }
  double marginal(const py::handle& label, const py::handle& position) const {
    const std::string y = text_argument(label, argument_name("Tagger.marginal", "y"));
    const auto t = integer_argument(position, argument_name("Tagger.marginal", "pos"), 0,
                                    std::numeric_limits<std::int64_t>::max());
    if (static_cast<std::size_t>(t) >= length())
      throw py::value_error("Tagger.marginal(): pos " + std::to_string(t) + " is out of range: the sequence has " +
                            std::to_string(length()) + " items");
    const auto id = label_id(y, "Tagger.marginal");
    return marginals()[static_cast<std::size_t>(t) * model_->label_count() + id];
  }
  // Every position's {label: P}, for sklearn-crfsuite's predict_marginals.
  py::list marginal_dicts() const {
    const auto& m = marginals();
    const std::uint32_t L = model_->label_count();
    py::list out;
    for (std::size_t t = 0; t < length(); ++t) {
      py::dict d;
      for (std::uint32_t y = 0; y < L; ++y) d[py::str(std::string(model_->label_name(y)))] = m[t * L + y];
      out.append(d);
    }
    return out;
  }
  double probability(const py::handle& yseq) const {
    const auto labels = strings_argument(yseq, argument_name("Tagger.probability", "yseq"));
    if (labels.size() != length())
      throw py::value_error("Tagger.probability(): yseq has " + std::to_string(labels.size()) +
                            " labels, the sequence " + std::to_string(length()) + " items");
    std::vector<std::uint32_t> ids;
    for (const auto& l : labels) ids.push_back(label_id(l, "Tagger.probability"));
    py::gil_scoped_release release;
    return std::exp(model_->log_probability(sequence_, ids));
  }

 private:
  std::uint32_t label_id(const std::string& label, const char* function) const {
    const auto id = model_->labels().find(label);
    if (!id) throw py::value_error(std::string(function) + "(): unknown label '" + label + "' (labels() lists the model's)");
    return *id;
  }
  const std::vector<double>& marginals() const {
    std::call_once(marginals_once_, [&] {
      py::gil_scoped_release release;
      marginals_ = model_->marginals(sequence_);
    });
    return marginals_;
  }
  std::shared_ptr<const crf::Model> model_;
  crf::EncodedSequence sequence_;
  mutable std::once_flag marginals_once_;
  mutable std::vector<double> marginals_;
};

LoadedModel load(const py::handle& path_object) {
  const std::string path = path_argument(path_object, argument_name("Tagger.open", "name"));
  LoadedModel out;
  py::gil_scoped_release release;
  auto model = std::make_shared<crf::Model>(crf::load_model(path, &out.training));
  out.model = std::move(model);
  std::error_code ec;
  out.size = std::filesystem::file_size(path, ec);
  return out;
}

std::shared_ptr<Sequence> encode(const LoadedModel& m, const py::handle& xseq, const char* function) {
  const auto items = ItemSequence::parse(xseq, function);
  crf::EncodedSequence sequence;
  for (const auto& item : items->items) m.model->encode_item(item.named(), sequence);
  return std::make_shared<Sequence>(m.model, std::move(sequence));
}

// The attributes with a non-zero state weight, in id order (what CRFsuite's model file keeps).
std::vector<std::uint32_t> active_attribute_ids(const crf::Model& m) {
  std::vector<std::uint32_t> out;
  const auto& index = m.index();
  for (std::uint32_t a = 0; a < index.attribute_count(); ++a)
    for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p)
      if (m.weights()[p] != 0) {
        out.push_back(a);
        break;
      }
  return out;
}

// python-crfsuite's info(): header, labels and attributes ({name: "id"}), transitions and
// state features ({(a, b): weight}, the non-zero ones).  START/END weights are not CRFsuite
// transitions; they are under info()["start"], ["end"].
py::dict model_info(const LoadedModel& m) {
  const crf::Model& model = *m.model;
  const auto& index = model.index();
  const auto& w = model.weights();
  const std::uint32_t L = model.label_count();
  const auto attributes = active_attribute_ids(model);
  py::dict header, labels, attrs, transitions, states, start, end, training;
  header["magic"] = "lCRF";
  header["size"] = std::to_string(m.size);
  header["type"] = "FOMC";
  header["version"] = "100";
  header["num_features"] = std::to_string(model.active_features());
  header["num_labels"] = std::to_string(L);
  header["num_attrs"] = std::to_string(attributes.size());
  header["format"] = "explica CrfModel record file";
  for (std::uint32_t y = 0; y < L; ++y) labels[py::str(std::string(model.label_name(y)))] = std::to_string(y);
  for (std::size_t k = 0; k < attributes.size(); ++k)
    attrs[py::str(std::string(model.attributes().name(attributes[k])))] = std::to_string(k);
  for (std::uint32_t i = 0; i < L; ++i)
    for (std::uint32_t j = 0; j < L; ++j)
      if (const double v = w[index.transition_offset() + std::size_t{i} * L + j]; v != 0)
        transitions[py::make_tuple(std::string(model.label_name(i)), std::string(model.label_name(j)))] = v;
  for (const auto a : attributes) {
    const std::string name(model.attributes().name(a));
    for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p)
      if (w[p] != 0) states[py::make_tuple(name, std::string(model.label_name(index.feature_label[p])))] = w[p];
  }
  for (std::uint32_t y = 0; y < L; ++y) {
    if (const double v = w[index.start_offset() + y]; v != 0) start[py::str(std::string(model.label_name(y)))] = v;
    if (const double v = w[index.end_offset() + y]; v != 0) end[py::str(std::string(model.label_name(y)))] = v;
  }
  for (const auto& kv : m.training) training[py::str(kv.key)] = kv.value;
  py::dict out;
  out["header"] = header;
  out["labels"] = labels;
  out["attributes"] = attrs;
  out["transitions"] = transitions;
  out["state_features"] = states;
  out["start"] = start;
  out["end"] = end;
  out["training"] = training;
  return out;
}

// CRFsuite's `crfsuite dump` text (python-crfsuite's Tagger.dump): the same sections and line
// shapes, weights with 6 decimals.
std::string dump_text(const LoadedModel& m) {
  const crf::Model& model = *m.model;
  const auto& index = model.index();
  const auto& w = model.weights();
  const std::uint32_t L = model.label_count();
  const auto attributes = active_attribute_ids(model);
  std::string out = "FILEHEADER = {\n  magic: lCRF\n";
  out += fmt::format("  size: {}\n  type: FOMC\n  version: 100\n  num_features: {}\n  num_labels: {}\n  num_attrs: {}\n",
                     m.size, model.active_features(), L, attributes.size());
  out += "}\n\nLABELS = {\n";
  for (std::uint32_t y = 0; y < L; ++y) out += fmt::format("  {:5}: {}\n", y, model.label_name(y));
  out += "}\n\nATTRIBUTES = {\n";
  for (std::size_t k = 0; k < attributes.size(); ++k) out += fmt::format("  {:5}: {}\n", k, model.attributes().name(attributes[k]));
  out += "}\n\nTRANSITIONS = {\n";
  for (std::uint32_t i = 0; i < L; ++i)
    for (std::uint32_t j = 0; j < L; ++j)
      if (const double v = w[index.transition_offset() + std::size_t{i} * L + j]; v != 0)
        out += fmt::format("  (1) {} --> {}: {:.6f}\n", model.label_name(i), model.label_name(j), v);
  out += "}\n\nSTATE_FEATURES = {\n";
  for (const auto a : attributes)
    for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p)
      if (w[p] != 0)
        out += fmt::format("  (0) {} --> {}: {:.6f}\n", model.attributes().name(a),
                           model.label_name(index.feature_label[p]), w[p]);
  out += "}\n\n";
  return out;
}

}  // namespace

void add_crf(py::module_& m) {
  py::class_<ItemSequence, std::shared_ptr<ItemSequence>>(m, "ItemSequence",
                                                          "Items parsed once (python-crfsuite's ItemSequence)")
      .def(py::init([](const py::object& xseq) {
             return std::const_pointer_cast<ItemSequence>(ItemSequence::parse(xseq, "ItemSequence"));
           }),
           py::arg("pyseq"))
      .def("items", &ItemSequence::as_dicts, "The prepared items: a list of {attribute: value} dicts")
      .def("__len__", [](const ItemSequence& s) { return s.items.size(); })
      .def("__repr__", [](const ItemSequence& s) { return fmt::format("<ItemSequence of size {}>", s.items.size()); });

  py::class_<Trainer>(m, "_Trainer", "The compiled core of Trainer (explica/_crf.py)")
      .def(py::init([](bool crfsuite_features, const py::object& threads) {
             return std::make_unique<Trainer>(crfsuite_features, threads);
           }),
           py::arg("crfsuite_features"), py::arg("threads") = 1)
      .def("select", &Trainer::select, py::arg("algorithm"), py::arg("type") = "crf1d")
      .def_property_readonly("algorithm", &Trainer::algorithm)
      .def("append", &Trainer::append, py::arg("xseq"), py::arg("yseq"), py::arg("group") = 0)
      .def("set", &Trainer::set, py::arg("name"), py::arg("value"))
      .def("get", &Trainer::get, py::arg("name"))
      .def("parameters", &Trainer::parameters, py::arg("all"))
      .def("help", &Trainer::help, py::arg("name"))
      .def("train", &Trainer::train, py::arg("model"), py::arg("holdout") = -1, py::arg("progress") = py::none())
      .def("clear", &Trainer::clear)
      .def("ensure_idle", &Trainer::ensure_idle, py::arg("call"));

  py::class_<LoadedModel, std::shared_ptr<LoadedModel>>(m, "_Model", "A loaded CrfModel file (immutable)")
      .def("labels",
           [](const LoadedModel& lm) {
             std::vector<std::string> out;
             for (std::uint32_t y = 0; y < lm.model->label_count(); ++y) out.emplace_back(lm.model->label_name(y));
             return out;
           })
      .def("encode", [](const LoadedModel& lm, const py::object& xseq, const char* function) { return encode(lm, xseq, function); },
           py::arg("xseq"), py::arg("function") = "Tagger.set")
      .def("info", &model_info)
      .def("dump", &dump_text);
  m.def("_load_model", [](const py::object& path) { return std::make_shared<LoadedModel>(load(path)); }, py::arg("path"));

  py::class_<Sequence, std::shared_ptr<Sequence>>(m, "_Sequence", "A sequence encoded for one model")
      .def("__len__", &Sequence::length)
      .def("tag", &Sequence::tag)
      .def("marginal", &Sequence::marginal, py::arg("y"), py::arg("pos"))
      .def("marginals", &Sequence::marginal_dicts)
      .def("probability", &Sequence::probability, py::arg("yseq"));
}

}  // namespace explica::python
