// The CRF from Python in python-crfsuite's shape, on the code of `explica train` and `explica tag`:
//   trainer = explica.Trainer(verbose=False)
//   trainer.append(xseq, yseq)            # items: {name: value} dicts, lists of names, ...
//   trainer.set_params({"c2": 1.0, "max_iterations": 50})
//   trainer.train("model.rec")            # the CrfModel file `explica train` writes, byte for byte
//   tagger = explica.Tagger(); tagger.open("model.rec")
//   tagger.tag(xseq); tagger.marginal("COLLECT>STORE", 3); tagger.probability(yseq)
// Item attributes follow python-crfsuite's ItemSequence: {"w": 1.0} a weighted attribute,
// {"w": "foo"} the attribute "w=foo" with value 1, {"p": {"a": 2.0}} "p:a" with 2.0, {"p": ["a"]}
// "p:a" with 1, ["a", "b"] binary attributes, and (an extension) [("a", 2.0)] pairs, which keep
// repeated names and their order as a FeatureSequence record's items do.  Options are checked by the train stage's table
// (the one `explica train -p` uses) when set, and the GIL is released while training.
#include <fmt/core.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/model.hpp"
#include "crf/model_file.hpp"
#include "crf/trainer.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/python/bindings.hpp"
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

void add_attributes(const py::handle& value, const std::string& prefix, Item& item) {
  if (py::isinstance<py::dict>(value)) {
    for (const auto& [k, v] : value.cast<py::dict>()) {
      const std::string key = prefix + std::string(py::str(k));
      if (py::isinstance<py::str>(v)) {
        item.names.push_back(key + "=" + v.cast<std::string>());
        item.values.push_back(1.0);
      } else if (py::isinstance<py::dict>(v) || py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) ||
                 py::isinstance<py::set>(v)) {
        add_attributes(v, key + ":", item);
      } else {
        item.names.push_back(key);
        item.values.push_back(v.cast<double>());
      }
    }
  } else if (py::isinstance<py::str>(value)) {
    item.names.push_back(prefix + value.cast<std::string>());
    item.values.push_back(1.0);
  } else {
    for (const auto& element : value) {
      if (py::isinstance<py::tuple>(element) && py::len(element) == 2) {  // (name, value): a weighted attribute
        const auto pair = element.cast<py::tuple>();
        item.names.push_back(prefix + std::string(py::str(pair[0])));
        item.values.push_back(pair[1].cast<double>());
      } else {
        item.names.push_back(prefix + std::string(py::str(element)));
        item.values.push_back(1.0);
      }
    }
  }
}

std::vector<Item> item_sequence(const py::iterable& xseq) {
  std::vector<Item> items;
  for (const auto& x : xseq) {
    Item item;
    if (py::isinstance<py::str>(x)) throw py::type_error("an item is a dict of attributes or a list of attribute names, not a str");
    add_attributes(x, "", item);
    for (const double v : item.values)
      if (!std::isfinite(v)) throw py::value_error("attribute values must be finite");
    items.push_back(std::move(item));
  }
  return items;
}

// Python values as the text `explica train -p NAME=VALUE` would give.
std::string option_text(const py::handle& value) {
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "1" : "0";
  if (py::isinstance<py::float_>(value)) return std::string(py::repr(value));
  return py::str(value);
}

class Trainer {
 public:
  Trainer(const std::string& algorithm, const py::object& params, bool verbose, unsigned threads) : verbose_(verbose) {
    set("algorithm", py::str(algorithm));
    set_checked("threads", threads);
    if (!params.is_none()) set_params(params.cast<py::dict>());
  }

  void append(const py::iterable& xseq, const std::vector<std::string>& yseq, const py::object& group) {
    if (trained_data_) throw py::value_error("append() after train(): make a new Trainer (or clear() this one)");
    const auto items = item_sequence(xseq);
    if (items.size() != yseq.size())
      throw py::value_error("xseq has " + std::to_string(items.size()) + " items, yseq " + std::to_string(yseq.size()) + " labels");
    for (std::size_t i = 0; i < items.size(); ++i) {
      if (yseq[i].empty()) throw py::value_error("labels must not be empty (item " + std::to_string(i) + ")");
      builder_.add_item(items[i].named(), yseq[i]);
    }
    builder_.end_sequence("python:" + std::to_string(sequences_++), group.is_none() ? std::string() : std::string(py::str(group)));
  }

  void set(const std::string& name, const py::handle& value) {
    const std::string text = option_text(value);
    crf::TrainerOptions scratch = options_;
    pipelines::set_checked_trainer_option(scratch, name, text, "Trainer option");
    options_ = scratch;
    params_[name] = text;
  }
  void set_checked(const std::string& name, unsigned threads) {
    if (threads > crf::kMaxTrainerThreads) throw cli::InputError("Trainer threads must be at most 1024");
    options_.threads = threads;
    params_[name] = std::to_string(threads);
  }
  void set_params(const py::dict& params) {
    for (const auto& [k, v] : params) {
      const std::string name = py::str(k);
      if (name == "threads")
        set_checked(name, v.cast<unsigned>());
      else
        set(name, v);
    }
  }
  py::dict get_params() const {
    py::dict out;
    for (const auto& [k, v] : params_) out[py::str(k)] = v;
    return out;
  }
  std::string get(const std::string& name) const {
    const auto it = params_.find(name);
    if (it == params_.end()) throw py::key_error("option '" + name + "' was not set (get_params() lists those set)");
    return it->second;
  }

  py::dict train(const std::string& model_path) {
    if (!trained_data_) {
      trained_data_ = std::make_unique<crf::Dataset>(builder_.finish());
      if (trained_data_->item_count() == 0) {
        trained_data_.reset();
        throw cli::InputError("no items in the data");
      }
    }
    crf::TrainerOptions options = options_;
    if (verbose_) {
      const auto start = std::chrono::steady_clock::now();
      options.on_iteration = [start](const crf::TrainingProgress& p) {  // explica train's progress line
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        fmt::print(stderr, "iteration {:4d}  objective {:.6g}  improvement {:.3g}  active {}  {:.1f} s\n", p.iteration,
                   p.objective, p.improvement, p.active_features, seconds);
        return true;
      };
    }
    crf::TrainingReport report;
    {
      py::gil_scoped_release release;
      crf::Model model;
      try {
        model = crf::train(*trained_data_, crf::all_sequences(*trained_data_), options, nullptr, &report);
      } catch (const std::invalid_argument& e) {
        throw cli::InputError(e.what());
      }
      crf::save_model(model_path, model, report.key_values(options));
    }
    py::dict out;
    out["algorithm"] = report.algorithm;
    out["iterations"] = report.iterations;
    out["objective"] = report.objective;
    out["features"] = report.features;
    out["active_features"] = report.active_features;
    out["sequences"] = report.sequences;
    out["items"] = report.items;
    out["stop_reason"] = report.stop_reason;
    return out;
  }

  void clear() {
    builder_ = crf::DatasetBuilder();
    trained_data_.reset();
    sequences_ = 0;
  }

 private:
  bool verbose_;
  crf::TrainerOptions options_;
  std::map<std::string, std::string> params_;
  crf::DatasetBuilder builder_;
  std::unique_ptr<crf::Dataset> trained_data_;
  std::size_t sequences_ = 0;
};

class Tagger {
 public:
  void open(const std::string& path) {
    std::vector<formats::KeyValue> training;
    auto model = std::make_unique<crf::Model>(crf::load_model(path, &training));
    model_ = std::move(model);
    training_ = std::move(training);
    sequence_.clear();
    marginals_.clear();
  }
  void close() {
    model_.reset();
    sequence_.clear();
    marginals_.clear();
  }
  const crf::Model& model() const {
    if (!model_) throw py::value_error("no model: call open(path) first");
    return *model_;
  }
  std::vector<std::string> labels() const {
    std::vector<std::string> out;
    for (std::uint32_t y = 0; y < model().label_count(); ++y) out.emplace_back(model().label_name(y));
    return out;
  }
  void set(const py::iterable& xseq) {
    const auto items = item_sequence(xseq);
    sequence_.clear();
    marginals_.clear();
    for (const auto& item : items) model().encode_item(item.named(), sequence_);
  }
  std::vector<std::string> tag(const py::object& xseq) {
    if (!xseq.is_none()) set(xseq);
    std::vector<std::uint32_t> y;
    {
      py::gil_scoped_release release;
      model().tag(sequence_, y);
    }
    std::vector<std::string> out;
    for (const auto id : y) out.emplace_back(model().label_name(id));
    return out;
  }
  std::uint32_t label_id(const std::string& label) const {
    const auto id = model().labels().find(label);
    if (!id) throw py::value_error("unknown label '" + label + "' (labels() lists the model's)");
    return *id;
  }
  double marginal(const std::string& label, std::size_t position) {
    if (position >= sequence_.length())
      throw py::index_error("position " + std::to_string(position) + " of a sequence of " + std::to_string(sequence_.length()));
    const auto y = label_id(label);
    if (marginals_.empty()) marginals_ = model().marginals(sequence_);
    return marginals_[position * model().label_count() + y];
  }
  double probability(const std::vector<std::string>& yseq) const {
    if (yseq.size() != sequence_.length())
      throw py::value_error("yseq has " + std::to_string(yseq.size()) + " labels, the sequence " + std::to_string(sequence_.length()) + " items");
    std::vector<std::uint32_t> ids;
    for (const auto& l : yseq) ids.push_back(label_id(l));
    return std::exp(model().log_probability(sequence_, ids));
  }
  py::dict info() const {
    py::dict out;
    out["labels"] = labels();
    out["attributes"] = model().attributes().size();
    out["active_features"] = model().active_features();
    py::dict training;
    for (const auto& kv : training_) training[py::str(kv.key)] = kv.value;
    out["training"] = training;
    return out;
  }

 private:
  std::unique_ptr<crf::Model> model_;
  std::vector<formats::KeyValue> training_;
  crf::EncodedSequence sequence_;
  std::vector<double> marginals_;
};

}  // namespace

void add_crf(py::module_& m) {
  py::class_<Trainer>(m, "Trainer", "A linear-chain CRF trainer in python-crfsuite's shape (explica train's code)")
      .def(py::init<const std::string&, const py::object&, bool, unsigned>(), py::arg("algorithm") = "lbfgs",
           py::arg("params") = py::none(), py::arg("verbose") = false, py::arg("threads") = 1)
      .def("append", &Trainer::append, py::arg("xseq"), py::arg("yseq"), py::arg("group") = py::none(),
           "Adds one sequence: xseq a list of items (attribute dicts or lists), yseq its labels")
      .def("select", [](Trainer& t, const std::string& algorithm, const std::string& type) {
             if (type != "crf1d") throw py::value_error("only type 'crf1d' (the linear chain)");
             t.set("algorithm", py::str(algorithm));
           },
           py::arg("algorithm"), py::arg("type") = "crf1d")
      .def("set", &Trainer::set, py::arg("name"), py::arg("value"),
           "Sets one option by its CRFsuite name (c1, c2, num_memories, max_iterations, period, delta, epsilon, "
           "max_linesearch, feature.possible_states, feature.possible_transitions, feature.start_end, algorithm, "
           "cg_tolerance, preconditioner); a bad value raises InputError as `explica train -p` does")
      .def("set_params", &Trainer::set_params, py::arg("params"))
      .def("get_params", &Trainer::get_params)
      .def("get", &Trainer::get, py::arg("name"))
      .def("params", [](const Trainer&) {
        std::vector<std::string> names;
        for (const auto& spec : pipelines::trainer_parameters()) names.push_back(spec.name);
        return names;
      })
      .def("train", &Trainer::train, py::arg("model"),
           "Trains on every appended sequence and writes the CrfModel file; returns iterations, objective, ...")
      .def("clear", &Trainer::clear);
  py::class_<Tagger>(m, "Tagger", "Tags sequences with a CrfModel file (explica tag's code)")
      .def(py::init<>())
      .def("open", &Tagger::open, py::arg("name"))
      .def("close", &Tagger::close)
      .def("labels", &Tagger::labels)
      .def("set", &Tagger::set, py::arg("xseq"))
      .def("tag", &Tagger::tag, py::arg("xseq") = py::none(), "Viterbi labels of xseq (or of the sequence set last)")
      .def("marginal", &Tagger::marginal, py::arg("y"), py::arg("pos"), "P(y at pos | x) of the sequence set last")
      .def("probability", &Tagger::probability, py::arg("yseq"), "P(yseq | x) of the sequence set last")
      .def("info", &Tagger::info)
      .def("__enter__", [](Tagger& t) -> Tagger& { return t; })
      .def("__exit__", [](Tagger& t, const py::object&, const py::object&, const py::object&) { t.close(); return false; });
}

}  // namespace explica::python
