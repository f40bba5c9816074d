#include "crf/trainer.hpp"

#include <charconv>
#include <cmath>
#include <fmt/core.h>
#include <limits>
#include <memory>
#include <stdexcept>

#include "crf/chain_hessian.hpp"
#include "crf/chain_objective.hpp"
#include "crf/quasi_newton.hpp"
#include "crf/sparse_fisher_preconditioner.hpp"
#include "crf/trust_region_newton.hpp"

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

void check_smooth(const TrainerOptions& options) {
  if (options.algorithm == Algorithm::newton && options.c1 > 0)
    throw std::invalid_argument(
        "algorithm newton needs a smooth objective, but c1 > 0 adds an L1 term: use algorithm=lbfgs (OWL-QN) "
        "for L1, or c1=0");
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

// The stopping options both optimisers share.
template <class OptimiserOptions>
OptimiserOptions stopping_options(const TrainerOptions& o) {
  OptimiserOptions out;
  out.max_iterations = o.max_iterations;
  out.period = o.period;
  out.delta = o.delta;
  out.epsilon = o.epsilon;
  return out;
}

template <class Result>
void record_outcome(const Result& r, TrainingReport& report) {
  report.iterations = r.iterations;
  report.evaluations = r.evaluations;
  report.objective = r.objective;
  report.stop_reason = r.stop_reason;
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

}  // namespace

const std::vector<TrainerOptionRange>& trainer_option_ranges() {
  constexpr double any = std::numeric_limits<double>::max();
  static const std::vector<TrainerOptionRange> table = {
      {"c1", false, 0, any},
      {"c2", false, 0, any},
      {"num_memories", true, 1, kMaxTrainerMemory},
      {"max_iterations", true, 0, static_cast<double>(std::numeric_limits<int>::max())},
      {"period", true, 1, kMaxTrainerPeriod},
      {"delta", false, 0, any},
      {"epsilon", false, 0, any, true},
      {"max_linesearch", true, 1, kMaxTrainerLineSearch},
      {"feature.possible_states", true, 0, 1},
      {"feature.possible_transitions", true, 0, 1},
      {"feature.start_end", true, 0, 1},
      {"cg_tolerance", false, 0, 1, true, true},
  };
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
  if (name == "max_iterations") return fmt::format("{}", o.max_iterations);
  if (name == "period") return fmt::format("{}", o.period);
  if (name == "delta") return fmt::format("{}", o.delta);
  if (name == "epsilon") return fmt::format("{}", o.epsilon);
  if (name == "max_linesearch") return fmt::format("{}", o.max_line_search);
  if (name == "feature.possible_states") return o.features.all_state_pairs ? "1" : "0";
  if (name == "feature.possible_transitions") return o.features.all_transitions ? "1" : "0";
  if (name == "feature.start_end") return o.features.start_end_transitions ? "1" : "0";
  if (name == "cg_tolerance") return fmt::format("{}", o.cg_tolerance);
  if (name == "preconditioner") return o.preconditioner ? "cholmod" : "none";
  if (name == "algorithm") return o.algorithm == Algorithm::newton ? "newton" : "lbfgs";
  throw std::invalid_argument("unknown trainer option '" + name + "'");
}

void validate_trainer_options(const TrainerOptions& o) {
  check_range("c1", o.c1);
  check_range("c2", o.c2);
  check_range("num_memories", o.memory);
  check_range("max_iterations", o.max_iterations);
  check_range("period", o.period);
  check_range("delta", o.delta);
  check_range("epsilon", o.epsilon);
  check_range("max_linesearch", o.max_line_search);
  check_range("cg_tolerance", o.cg_tolerance);
  if (o.threads > kMaxTrainerThreads)  // 0 runs as 1
    refuse("threads", std::to_string(o.threads), fmt::format("between 0 and {}", kMaxTrainerThreads));
  check_smooth(o);
}

std::vector<formats::KeyValue> TrainingReport::key_values(const TrainerOptions& o) const {
  std::vector<formats::KeyValue> out{{"algorithm", algorithm},
          {"c1", fmt::format("{}", o.c1)},
          {"c2", fmt::format("{}", o.c2)},
          {"num_memories", fmt::format("{}", o.memory)},
          {"period", fmt::format("{}", o.period)},
          {"delta", fmt::format("{}", o.delta)},
          {"epsilon", fmt::format("{}", o.epsilon)},
          {"max_iterations", fmt::format("{}", o.max_iterations)},
          {"feature.possible_states", o.features.all_state_pairs ? "1" : "0"},
          {"feature.possible_transitions", o.features.all_transitions ? "1" : "0"},
          {"feature.start_end", o.features.start_end_transitions ? "1" : "0"},
          {"sequences", fmt::format("{}", sequences)},
          {"items", fmt::format("{}", items)},
          {"features", fmt::format("{}", features)},
          {"active_features", fmt::format("{}", active_features)},
          {"iterations", fmt::format("{}", iterations)},
          {"evaluations", fmt::format("{}", evaluations)},
          {"objective", fmt::format("{:.17g}", objective)},
          {"stop_reason", stop_reason}};
  if (algorithm == "newton") {
    out.push_back({"cg_tolerance", fmt::format("{}", o.cg_tolerance)});
    out.push_back({"preconditioner", o.preconditioner ? "cholmod" : "none"});
    out.push_back({"hessian_products", fmt::format("{}", hessian_products)});
  }
  return out;
}

Model train(const Dataset& data, std::span<const std::uint32_t> sequences, const TrainerOptions& options,
            const Model* initial, TrainingReport* report) {
  if (data.labels.size() == 0) throw std::invalid_argument("cannot train a CRF without labeled items");
  validate_trainer_options(options);
  check_values(data, sequences);
  FeatureIndex index = build_feature_index(data, sequences, options.features);
  std::vector<double> w = initial_weights(data, index, initial);
  std::vector<std::uint32_t> disabled = disabled_features(data, sequences, index, options.features);
  for (const auto f : disabled) w[f] = 0;
  const std::size_t disabled_count = disabled.size();
  std::vector<std::uint32_t> sequence_list(sequences.begin(), sequences.end());
  ChainObjective objective(data, sequence_list, index, options.c2, options.threads, disabled);
  TrainingReport local;
  local.features = index.feature_count() - disabled_count;
  local.sequences = sequences.size();
  for (const auto s : sequences) local.items += data.sequence_length(s);
  auto progress = [&](const IterationInfo& info) {
    if (!options.on_iteration) return true;
    TrainingProgress p;
    p.iteration = info.iteration;
    p.objective = info.objective;
    p.improvement = info.improvement;
    p.gradient_norm = info.gradient_norm;
    p.evaluations = info.evaluations;
    p.active_features = info.active;
    return options.on_iteration(p);
  };
  auto f = [&](std::span<const double> x, std::span<double> g) { return objective.evaluate(x, g); };
  if (options.algorithm == Algorithm::newton) {
    ChainHessian hessian(data, std::move(sequence_list), index, options.c2, options.threads, std::move(disabled));
    std::unique_ptr<SparseFisherPreconditioner> fisher;
    if (options.preconditioner) fisher = std::make_unique<SparseFisherPreconditioner>(hessian);
    TrustRegionProblem problem;
    problem.objective = f;
    problem.set_point = [&](std::span<const double> x) {
      hessian.set_point(x);
      if (fisher) fisher->factorize();
    };
    problem.hessian_product = [&](std::span<const double> v, std::span<double> hv) { hessian.multiply(v, hv); };
    if (fisher) problem.precondition = [&](std::span<const double> r, std::span<double> z) { fisher->solve(r, z); };
    auto tr = stopping_options<TrustRegionOptions>(options);
    tr.cg_tolerance = options.cg_tolerance;
    const auto r = minimize_trust_region_newton(problem, w, tr, progress);
    local.algorithm = "newton";
    record_outcome(r, local);
    local.hessian_products = r.hessian_products;
    if (fisher)
      local.preconditioner_seconds = fisher->statistics().assemble_seconds + fisher->statistics().factorize_seconds;
  } else {
    auto qn = stopping_options<QuasiNewtonOptions>(options);
    qn.memory = options.memory;
    qn.c1 = options.c1;
    qn.max_line_search = options.max_line_search;
    const auto r = minimize_quasi_newton(f, w, qn, progress);
    local.algorithm = options.c1 > 0 ? "owlqn" : "lbfgs";
    record_outcome(r, local);
  }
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
  else if (name == "feature.possible_states") o.features.all_state_pairs = parse_switch(name, value);
  else if (name == "feature.possible_transitions") o.features.all_transitions = parse_switch(name, value);
  else if (name == "feature.start_end") o.features.start_end_transitions = parse_switch(name, value);
  else if (name == "cg_tolerance") o.cg_tolerance = parse_number<double>(name, value);
  else if (name == "preconditioner") {
    if (value == "cholmod") o.preconditioner = true;
    else if (value == "none") o.preconditioner = false;
    else throw std::invalid_argument("option preconditioner: cholmod or none (got '" + value + "')");
  } else if (name == "algorithm") {
    if (value == "lbfgs") o.algorithm = Algorithm::lbfgs;
    else if (value == "newton") o.algorithm = Algorithm::newton;
    else throw std::invalid_argument("option algorithm: lbfgs or newton (got '" + value + "')");
  } else {
    throw std::invalid_argument("unknown trainer option '" + name +
                                "' (known: c1 c2 num_memories max_iterations period delta epsilon max_linesearch "
                                "feature.possible_states feature.possible_transitions feature.start_end algorithm "
                                "cg_tolerance preconditioner)");
  }
  validate_trainer_options(o);
  options = std::move(o);
}

}  // namespace explica::crf
