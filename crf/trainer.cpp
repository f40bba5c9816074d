#include "crf/trainer.hpp"

#include <charconv>
#include <cmath>
#include <fmt/core.h>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>

#include "crf/holdout_evaluation.hpp"
#include "crf/training_algorithm.hpp"

namespace explica::crf {
namespace {

std::vector<double> initial_weights(const Dataset& data, const FeatureIndex& index, const Model* initial) {
  std::vector<double> w(index.feature_count(), 0.0);
  if (!initial) return w;
  const std::uint32_t L = index.label_count;
  std::vector<std::int64_t> label_in_model(L, -1);
  for (std::uint32_t y = 0; y < L; ++y)
    if (auto id = initial->labels().find(data.labels.name(y))) label_in_model[y] = *id;
  const FeatureIndex& old = initial->index();
  const auto& old_w = initial->weights();
  for (std::uint32_t a = 0; a < index.attribute_count(); ++a) {
    if (index.attribute_begin[a] == index.attribute_begin[a + 1]) continue;
    auto old_a = initial->attributes().find(data.attributes.name(a));
    if (!old_a) continue;
    for (auto p = index.attribute_begin[a]; p < index.attribute_begin[a + 1]; ++p) {
      const auto y = label_in_model[index.feature_label[p]];
      if (y < 0) continue;
      const auto f = old.state_feature(*old_a, static_cast<std::uint32_t>(y));
      if (f >= 0) w[p] = old_w[static_cast<std::size_t>(f)];
    }
  }
  const std::uint32_t old_L = old.label_count;
  for (std::uint32_t i = 0; i < L; ++i) {
    if (label_in_model[i] < 0) continue;
    const auto oi = static_cast<std::size_t>(label_in_model[i]);
    w[index.start_offset() + i] = old_w[old.start_offset() + oi];
    w[index.end_offset() + i] = old_w[old.end_offset() + oi];
    for (std::uint32_t j = 0; j < L; ++j)
      if (label_in_model[j] >= 0)
        w[index.transition_offset() + std::size_t{i} * L + j] =
            old_w[old.transition_offset() + oi * old_L + static_cast<std::size_t>(label_in_model[j])];
  }
  return w;
}

// Attribute values must be finite: one nan makes every objective nan.
void check_values(const Dataset& data, std::span<const std::uint32_t> sequences) {
  if (data.binary()) return;
  std::vector<std::uint32_t> ids;
  for (const auto s : sequences) {
    const double* values = data.sequence_value_data(s);
    if (!values) continue;
    const auto n = data.sequence_occurrences(s);
    for (std::uint64_t k = 0; k < n; ++k)
      if (!std::isfinite(values[k])) {
        data.decode_attributes(s, ids);
        throw std::invalid_argument(fmt::format("sequence '{}': attribute '{}' has the value {}, which is not finite",
                                                data.sequence_ids[s], data.attributes.name(ids[k]), values[k]));
      }
  }
}

template <class T>
T parse_number(const std::string& name, const std::string& value) {
  T out{};
  const auto* end = value.data() + value.size();
  auto [ptr, ec] = std::from_chars(value.data(), end, out);
  if (ec == std::errc::result_out_of_range && ptr == end)
    throw std::invalid_argument("option " + name + ": '" + value + "' is out of range");
  if (ec != std::errc() || ptr != end || value.empty())
    throw std::invalid_argument("option " + name + ": not a number: '" + value + "'");
  return out;
}

bool parse_switch(const std::string& name, const std::string& value) {
  if (value == "0") return false;
  if (value == "1") return true;
  throw std::invalid_argument("option " + name + ": 0 or 1 (got '" + value + "')");
}

[[noreturn]] void refuse(const std::string& name, const std::string& value, const std::string& allowed) {
  throw std::invalid_argument("trainer option " + name + " = " + value + ": must be " + allowed);
}

// "between 1 and 1024", "a finite number >= 0", "a number between 0 and 1 (both excluded)".
std::string allowed_text(const TrainerOptionRange& r) {
  if (r.integer)
    return fmt::format("between {} and {}", static_cast<long long>(r.min), static_cast<long long>(r.max));
  if (r.max == std::numeric_limits<double>::max())
    return fmt::format("a finite number {} {}", r.min_excluded ? ">" : ">=", r.min);
  if (r.min_excluded && r.max_excluded) return fmt::format("a number between {} and {} (both excluded)", r.min, r.max);
  return fmt::format("a number in {}{}, {}{}", r.min_excluded ? "(" : "[", r.min, r.max, r.max_excluded ? ")" : "]");
}

void check_range(const std::string& name, double value) {
  const TrainerOptionRange& r = *find_trainer_option_range(name);
  const bool low = r.min_excluded ? !(value > r.min) : !(value >= r.min);
  const bool high = r.max_excluded ? !(value < r.max) : !(value <= r.max);
  if (!std::isfinite(value) || low || high)
    refuse(name, r.integer ? std::to_string(static_cast<long long>(value)) : fmt::format("{}", value), allowed_text(r));
}


// The shared options' defaults when an algorithm declares none (a default TrainerOptions' values).
constexpr int kDefaultMaxIterations = 0;
constexpr double kDefaultDelta = 1e-5;
constexpr double kDefaultEpsilon = 1e-5;

const AlgorithmParameter* declared(const TrainingAlgorithm& algorithm, std::string_view name) {
  for (const auto& p : algorithm.parameters())
    if (name == p.name) return &p;
  return nullptr;
}

// The first algorithm declaring `name` as its own, and that declaration (nullptr: none does).
const AlgorithmParameter* own_parameter(std::string_view name) {
  for (const auto* a : training_algorithms())
    if (const auto* p = declared(*a, name); p && p->own) return p;
  return nullptr;
}

const TrainingAlgorithm& algorithm_of(const TrainerOptions& o) {
  const auto* a = find_training_algorithm(o.algorithm);
  if (!a) refuse("algorithm", o.algorithm, training_algorithm_names());
  return *a;
}

// An unset shared option's value for `algorithm` (its declared default, else the shared one).
double shared_default(const TrainingAlgorithm& algorithm, std::string_view name, double fallback) {
  const auto* p = declared(algorithm, name);
  return p && !std::isnan(p->default_value) ? p->default_value : fallback;
}

double own_value(const TrainerOptions& o, const TrainingAlgorithm& algorithm, std::string_view name) {
  if (const auto it = o.algorithm_options.find(name); it != o.algorithm_options.end()) return it->second;
  const auto* p = declared(algorithm, name);
  if (!p || !p->own) p = own_parameter(name);
  if (!p) throw std::invalid_argument("unknown trainer option '" + std::string(name) + "'");
  return p->default_value;
}

std::string number_text(double v, bool integer) {
  return integer ? fmt::format("{}", static_cast<long long>(v)) : fmt::format("{}", v);
}

}  // namespace

TrainingProblem::TrainingProblem(const Dataset& data_, std::span<const std::uint32_t> sequences_,
                                 const FeatureIndex& index_, std::vector<std::uint32_t> disabled_,
                                 const TrainerOptions& options_)
    : data(data_), sequences(sequences_), index(index_), disabled(std::move(disabled_)), options(options_) {}

int TrainingProblem::max_iterations() const {
  return options.max_iterations ? *options.max_iterations
                                : static_cast<int>(shared_default(algorithm_of(options), "max_iterations", kDefaultMaxIterations));
}
double TrainingProblem::delta() const {
  return options.delta ? *options.delta : shared_default(algorithm_of(options), "delta", kDefaultDelta);
}
double TrainingProblem::epsilon() const {
  return options.epsilon ? *options.epsilon : shared_default(algorithm_of(options), "epsilon", kDefaultEpsilon);
}
double TrainingProblem::option(std::string_view name) const { return own_value(options, algorithm_of(options), name); }

std::vector<char> TrainingProblem::disabled_mask() const {
  std::vector<char> mask(index.feature_count(), 0);
  for (const auto f : disabled) mask[f] = 1;
  return mask;
}

bool TrainingProblem::report(TrainingProgress& progress, std::span<const double> w) const {
  if (!options.on_iteration) return true;
  const auto now = std::chrono::steady_clock::now();
  progress.seconds = std::chrono::duration<double>(now - last_report_).count();
  last_report_ = now;
  progress.features = index.feature_count() - disabled.size();
  double norm2 = 0;
  std::size_t active = 0;
  for (const double x : w) {
    norm2 += x * x;
    active += x != 0;
  }
  progress.feature_norm = std::sqrt(norm2);
  if (progress.active_features == 0) progress.active_features = active;
  HoldoutScores holdout;
  if (!options.holdout.empty()) {
    holdout = evaluate_holdout(data, options.holdout, index, w);
    progress.holdout = &holdout;
  }
  const bool go_on = options.on_iteration(progress);
  progress.holdout = nullptr;
  return go_on;
}

std::vector<formats::KeyValue> TrainingAlgorithm::key_values(const TrainerOptions& o, const TrainingReport& r) const {
  std::vector<formats::KeyValue> out{{"algorithm", r.algorithm}};
  for (const auto& p : parameters()) out.push_back({p.name, resolved_option_text(o, *this, p)});
  out.push_back({"feature.minfreq", fmt::format("{}", o.features.min_frequency)});
  out.push_back({"feature.possible_states", o.features.all_state_pairs ? "1" : "0"});
  out.push_back({"feature.possible_transitions", o.features.all_transitions ? "1" : "0"});
  out.push_back({"feature.start_end", o.features.start_end_transitions ? "1" : "0"});
  out.push_back({"sequences", fmt::format("{}", r.sequences)});
  out.push_back({"items", fmt::format("{}", r.items)});
  out.push_back({"features", fmt::format("{}", r.features)});
  out.push_back({"active_features", fmt::format("{}", r.active_features)});
  out.push_back({"iterations", fmt::format("{}", r.iterations)});
  out.push_back({"objective", fmt::format("{:.17g}", r.objective)});
  out.push_back({"stop_reason", r.stop_reason});
  out.insert(out.end(), r.algorithm_values.begin(), r.algorithm_values.end());
  return out;
}

std::vector<formats::KeyValue> batch_key_values(const TrainerOptions& o, const TrainingReport& r) {
  const TrainingAlgorithm& a = algorithm_of(o);
  std::vector<formats::KeyValue> out{{"algorithm", r.algorithm},
          {"c1", fmt::format("{}", o.c1)},
          {"c2", fmt::format("{}", o.c2)},
          {"num_memories", fmt::format("{}", o.memory)},
          {"period", fmt::format("{}", o.period)},
          {"delta", fmt::format("{}", o.delta ? *o.delta : shared_default(a, "delta", kDefaultDelta))},
          {"epsilon", fmt::format("{}", o.epsilon ? *o.epsilon : shared_default(a, "epsilon", kDefaultEpsilon))},
          {"max_iterations", fmt::format("{}", o.max_iterations ? *o.max_iterations : kDefaultMaxIterations)},
          {"feature.possible_states", o.features.all_state_pairs ? "1" : "0"},
          {"feature.possible_transitions", o.features.all_transitions ? "1" : "0"},
          {"feature.start_end", o.features.start_end_transitions ? "1" : "0"},
          {"sequences", fmt::format("{}", r.sequences)},
          {"items", fmt::format("{}", r.items)},
          {"features", fmt::format("{}", r.features)},
          {"active_features", fmt::format("{}", r.active_features)},
          {"iterations", fmt::format("{}", r.iterations)},
          {"evaluations", fmt::format("{}", r.evaluations)},
          {"objective", fmt::format("{:.17g}", r.objective)},
          {"stop_reason", r.stop_reason}};
  // Options added after the first model files: written only where they differ from their
  // defaults, so that models trained without them keep their bytes.
  if (o.features.min_frequency != 0) out.push_back({"feature.minfreq", fmt::format("{}", o.features.min_frequency)});
  if (o.line_search != TrainerOptions{}.line_search) out.push_back({"linesearch", o.line_search});
  out.insert(out.end(), r.algorithm_values.begin(), r.algorithm_values.end());
  return out;
}

std::string resolved_option_text(const TrainerOptions& o, const TrainingAlgorithm& a, const AlgorithmParameter& p) {
  if (p.own) return number_text(own_value(o, a, p.name), p.range.integer);
  const std::string_view name = p.name;
  if (name == "max_iterations")
    return fmt::format("{}", o.max_iterations ? *o.max_iterations
                                              : static_cast<int>(shared_default(a, name, kDefaultMaxIterations)));
  if (name == "delta") return fmt::format("{}", o.delta ? *o.delta : shared_default(a, name, kDefaultDelta));
  if (name == "epsilon") return fmt::format("{}", o.epsilon ? *o.epsilon : shared_default(a, name, kDefaultEpsilon));
  return trainer_option_value(o, p.name);
}

const std::vector<TrainerOptionRange>& trainer_option_ranges() {
  static const std::vector<TrainerOptionRange> table = [] {
    constexpr double any = std::numeric_limits<double>::max();
    std::vector<TrainerOptionRange> t = {
        {"c1", false, 0, any},
        {"c2", false, 0, any},
        {"num_memories", true, 1, kMaxTrainerMemory},
        {"max_iterations", true, 0, static_cast<double>(std::numeric_limits<int>::max())},
        {"period", true, 1, kMaxTrainerPeriod},
        {"delta", false, 0, any},
        // >= 0: CRFsuite's online algorithms default to 0 (their mean-loss test); for L-BFGS
        // 0 leaves only an exactly zero gradient to the gradient test, as in liblbfgs.
        {"epsilon", false, 0, any},
        {"max_linesearch", true, 1, kMaxTrainerLineSearch},
        {"feature.minfreq", false, 0, any},
        {"feature.possible_states", true, 0, 1},
        {"feature.possible_transitions", true, 0, 1},
        {"feature.start_end", true, 0, 1},
        {"cg_tolerance", false, 0, 1, true, true},
    };
    std::set<std::string> seen;
    for (const auto* a : training_algorithms())
      for (const auto& p : a->parameters())
        if (p.own && seen.insert(p.name).second) t.push_back(p.range);
    return t;
  }();
  return table;
}

const TrainerOptionRange* find_trainer_option_range(const std::string& name) {
  for (const auto& r : trainer_option_ranges())
    if (name == r.name) return &r;
  return nullptr;
}

std::string trainer_option_value(const TrainerOptions& o, const std::string& name) {
  if (name == "c1") return fmt::format("{}", o.c1);
  if (name == "c2") return fmt::format("{}", o.c2);
  if (name == "num_memories") return fmt::format("{}", o.memory);
  if (name == "max_iterations" || name == "delta" || name == "epsilon") {
    const TrainingAlgorithm& a = algorithm_of(o);
    const AlgorithmParameter shared{name.c_str(), ""};
    return resolved_option_text(o, a, shared);
  }
  if (name == "period") return fmt::format("{}", o.period);
  if (name == "max_linesearch") return fmt::format("{}", o.max_line_search);
  if (name == "linesearch") return o.line_search;
  if (name == "feature.minfreq") return fmt::format("{}", o.features.min_frequency);
  if (name == "feature.possible_states") return o.features.all_state_pairs ? "1" : "0";
  if (name == "feature.possible_transitions") return o.features.all_transitions ? "1" : "0";
  if (name == "feature.start_end") return o.features.start_end_transitions ? "1" : "0";
  if (name == "cg_tolerance") return fmt::format("{}", o.cg_tolerance);
  if (name == "preconditioner") return o.preconditioner ? "cholmod" : "none";
  if (name == "algorithm") return algorithm_of(o).name();
  if (const auto* p = own_parameter(name)) return number_text(own_value(o, algorithm_of(o), name), p->range.integer);
  throw std::invalid_argument("unknown trainer option '" + name + "'");
}

void validate_trainer_options(const TrainerOptions& o) {
  const TrainingAlgorithm& algorithm = algorithm_of(o);
  check_range("c1", o.c1);
  check_range("c2", o.c2);
  check_range("num_memories", o.memory);
  if (o.max_iterations) check_range("max_iterations", *o.max_iterations);
  check_range("period", o.period);
  if (o.delta) check_range("delta", *o.delta);
  if (o.epsilon) check_range("epsilon", *o.epsilon);
  check_range("max_linesearch", o.max_line_search);
  check_range("feature.minfreq", o.features.min_frequency);
  check_range("cg_tolerance", o.cg_tolerance);
  for (const auto& [name, value] : o.algorithm_options) {
    if (!own_parameter(name)) throw std::invalid_argument("unknown trainer option '" + name + "'");
    check_range(name, value);
  }
  if (o.threads > kMaxTrainerThreads)  // 0 runs as 1
    refuse("threads", std::to_string(o.threads), fmt::format("between 0 and {}", kMaxTrainerThreads));
  algorithm.validate(o);
}

std::vector<formats::KeyValue> TrainingReport::key_values(const TrainerOptions& o) const {
  return algorithm_of(o).key_values(o, *this);
}

namespace {

void check_holdout(const Dataset& data, std::span<const std::uint32_t> sequences, const TrainerOptions& options) {
  if (options.holdout.empty()) return;
  std::vector<char> training(data.sequence_count(), 0);
  for (const auto s : sequences) training[s] = 1;
  for (const auto s : options.holdout) {
    if (s >= data.sequence_count())
      throw std::invalid_argument(fmt::format("holdout sequence {} of a data set of {}", s, data.sequence_count()));
    if (training[s])
      throw std::invalid_argument(fmt::format("sequence '{}' is both trained on and held out", data.sequence_ids[s]));
  }
}

}  // namespace

Model train(const Dataset& data, std::span<const std::uint32_t> sequences, const TrainerOptions& options,
            const Model* initial, TrainingReport* report) {
  if (data.labels.size() == 0) throw std::invalid_argument("cannot train a CRF without labeled items");
  validate_trainer_options(options);
  check_values(data, sequences);
  check_holdout(data, sequences, options);
  const TrainingAlgorithm& algorithm = algorithm_of(options);
  FeatureIndex index = build_feature_index(data, sequences, options.features);
  std::vector<double> w = initial_weights(data, index, initial);
  std::vector<std::uint32_t> disabled = disabled_features(data, sequences, index, options.features);
  for (const auto f : disabled) w[f] = 0;
  TrainingReport local;
  local.features = index.feature_count() - disabled.size();
  local.sequences = sequences.size();
  for (const auto s : sequences) local.items += data.sequence_length(s);
  const TrainingProblem problem(data, sequences, index, std::move(disabled), options);
  TrainingOutcome r = algorithm.train(problem, w);
  local.algorithm = r.algorithm.empty() ? algorithm.name() : r.algorithm;
  local.iterations = r.iterations;
  local.evaluations = r.evaluations;
  local.objective = r.objective;
  local.stop_reason = r.stop_reason;
  local.hessian_products = r.hessian_products;
  local.preconditioner_seconds = r.preconditioner_seconds;
  local.algorithm_values = std::move(r.values);
  // A non-finite objective or weight (attribute values so large that the scores overflow) must
  // not become a model file that tags everything alike.
  bool finite = std::isfinite(local.objective);
  for (const double x : w) finite = finite && std::isfinite(x);
  if (!finite)
    throw TrainingError(fmt::format("training diverged: the objective is {} after {} iterations (stopped by {}); "
                                    "no model is made.  Look for huge attribute values in the data",
                                    local.objective, local.iterations, local.stop_reason));
  Model model(data.attributes, data.labels, std::move(index), std::move(w));
  local.active_features = model.active_features();
  if (report) *report = local;
  return model;
}

void set_trainer_option(TrainerOptions& options, const std::string& name, const std::string& value) {
  TrainerOptions o = options;  // committed only when valid
  if (name == "c1") o.c1 = parse_number<double>(name, value);
  else if (name == "c2") o.c2 = parse_number<double>(name, value);
  else if (name == "num_memories") o.memory = parse_number<int>(name, value);
  else if (name == "max_iterations") o.max_iterations = parse_number<int>(name, value);
  else if (name == "period") o.period = parse_number<int>(name, value);
  else if (name == "delta") o.delta = parse_number<double>(name, value);
  else if (name == "epsilon") o.epsilon = parse_number<double>(name, value);
  else if (name == "max_linesearch") o.max_line_search = parse_number<int>(name, value);
  else if (name == "linesearch") {
    if (value != "MoreThuente" && value != "Backtracking" && value != "StrongBacktracking")
      throw std::invalid_argument("option linesearch: MoreThuente, Backtracking or StrongBacktracking (got '" + value + "')");
    o.line_search = value;
  } else if (name == "feature.minfreq") o.features.min_frequency = parse_number<double>(name, value);
  else if (name == "feature.possible_states") o.features.all_state_pairs = parse_switch(name, value);
  else if (name == "feature.possible_transitions") o.features.all_transitions = parse_switch(name, value);
  else if (name == "feature.start_end") o.features.start_end_transitions = parse_switch(name, value);
  else if (name == "cg_tolerance") o.cg_tolerance = parse_number<double>(name, value);
  else if (name == "preconditioner") {
    if (value == "cholmod") o.preconditioner = true;
    else if (value == "none") o.preconditioner = false;
    else throw std::invalid_argument("option preconditioner: cholmod or none (got '" + value + "')");
  } else if (name == "algorithm") {
    const auto* a = find_training_algorithm(value);
    if (!a) throw std::invalid_argument("option algorithm: " + training_algorithm_names() + " (got '" + value + "')");
    o.algorithm = a->name();
  } else if (const auto* p = own_parameter(name)) {
    o.algorithm_options[name] =
        p->range.integer ? static_cast<double>(parse_number<long long>(name, value)) : parse_number<double>(name, value);
  } else {
    std::string known = "c1 c2 num_memories max_iterations period delta epsilon linesearch max_linesearch feature.minfreq "
                        "feature.possible_states feature.possible_transitions feature.start_end algorithm cg_tolerance "
                        "preconditioner";
    std::set<std::string> seen;
    for (const auto* a : training_algorithms())
      for (const auto& q : a->parameters())
        if (q.own && seen.insert(q.name).second) known += std::string(" ") + q.name;
    throw std::invalid_argument("unknown trainer option '" + name + "' (known: " + known + ")");
  }
  validate_trainer_options(o);
  options = std::move(o);
}

}  // namespace explica::crf
