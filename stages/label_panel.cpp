#include "stages/label_panel.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>

#include "stages/label_encoding.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/portable_random.hpp"

namespace explica::stages {
namespace {

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto end = text.find(separator, start);
    std::string part = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const auto first = part.find_first_not_of(' '), last = part.find_last_not_of(' ');
    parts.push_back(first == std::string::npos ? "" : part.substr(first, last - first + 1));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return parts;
}

// One value for all, or one per annotator; a shorter list repeats (grid,straight for four
// annotators = grid,straight,grid,straight), so the stage's defaults fit any panel size.
std::vector<std::string> per_annotator(const std::string& parameter, const std::string& text, unsigned annotators) {
  const auto values = split(text, ',');
  if (values.size() > annotators)
    throw std::invalid_argument(fmt::format("panel parameter {} = '{}': {} values for {} annotators (give one value "
                                            "for all or at most one per annotator, comma-separated)",
                                            parameter, text, values.size(), annotators));
  std::vector<std::string> out;
  for (unsigned k = 0; k < annotators; ++k) out.push_back(values[k % values.size()]);
  return out;
}

double probability(const std::string& parameter, const std::string& value) {
  std::size_t used = 0;
  double p = NAN;
  try {
    p = std::stod(value, &used);
  } catch (const std::exception&) {
  }
  if (used != value.size() || !(p >= 0 && p <= 1))
    throw std::invalid_argument("panel parameter " + parameter + " = '" + value + "': not a probability in [0, 1]");
  return p;
}

// Uniform in [0, 1) from 53 bits: the same number with every standard library.
double unit(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

}  // namespace

PanelParameters parse_panel_parameters(unsigned annotators, std::uint64_t seed, const std::string& noise,
                                       const std::string& lapses, const std::string& distance,
                                       const std::string& next, const std::string& tie_break,
                                       const std::string& sequences, const std::string& base,
                                       const std::string& horizon, const std::string& detours,
                                       const std::string& switches) {
  if (annotators == 0 || annotators > 64)
    throw std::invalid_argument("panel parameter annotators = " + std::to_string(annotators) + ": allowed 1..64");
  PanelParameters panel;
  panel.seed = seed;
  if (sequences == "each") panel.training = PanelTraining::each;
  else if (sequences == "majority") panel.training = PanelTraining::majority;
  else throw std::invalid_argument("panel parameter sequences = '" + sequences + "': allowed each, majority");
  if (base == "auto") panel.base = PanelBase::automatic;
  else if (base == "causal") panel.base = PanelBase::causal;
  else throw std::invalid_argument("panel parameter base = '" + base + "': allowed auto, causal");
  const auto n = per_annotator("noise", noise, annotators), l = per_annotator("lapses", lapses, annotators),
             d = per_annotator("distance", distance, annotators), x = per_annotator("next", next, annotators),
             t = per_annotator("tie_break", tie_break, annotators), h = per_annotator("horizon", horizon, annotators),
             o = per_annotator("detours", detours, annotators), w = per_annotator("switches", switches, annotators);
  for (unsigned k = 0; k < annotators; ++k) {
    AnnotatorProfile a;
    a.noise = probability("noise", n[k]);
    a.lapses = probability("lapses", l[k]);
    if (h[k].empty() || h[k].size() > 4 || h[k].find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("panel parameter horizon = '" + h[k] + "': a number of causal links 0..9999 (0 = none)");
    a.horizon = std::stoul(h[k]);
    if (o[k] == "true") a.detours = true;
    else if (o[k] != "false") throw std::invalid_argument("panel parameter detours = '" + o[k] + "': allowed true, false");
    if (w[k] == "true") a.switches = true;
    else if (w[k] != "false") throw std::invalid_argument("panel parameter switches = '" + w[k] + "': allowed true, false");
    if (d[k] == "grid") a.judgement.distance = rover::RoverDistance::grid;
    else if (d[k] == "straight") a.judgement.distance = rover::RoverDistance::straight_line;
    else throw std::invalid_argument("panel parameter distance = '" + d[k] + "': allowed grid, straight");
    if (x[k] == "optimal") a.judgement.next = rover::RoverNextGuess::optimal;
    else if (x[k] == "greedy") a.judgement.next = rover::RoverNextGuess::greedy;
    else throw std::invalid_argument("panel parameter next = '" + x[k] + "': allowed optimal, greedy");
    if (t[k] != "none") {
      const auto tasks = rover::rover_tasks();
      for (const auto& task : split(t[k], '>')) {
        if (std::find(tasks.begin(), tasks.end(), task) == tasks.end())
          throw std::invalid_argument("panel parameter tie_break = '" + t[k] +
                                      "': allowed none or an order of COLLECT, STORE, OBSERVE joined by '>'");
        a.judgement.tie_preference.push_back(task);
      }
    }
    panel.annotators.push_back(std::move(a));
  }
  return panel;
}

PanelParameters default_panel() {
  return parse_panel_parameters(3, 1, "0.1", "0", "grid,grid,straight", "optimal", "none", "each");
}

std::vector<std::string> describe_panel(const PanelParameters& panel, const PanelJudgementCounts& judged) {
  const bool none = judged.rover + judged.blocks + judged.causal == 0;
  const bool rover = none ? panel.base != PanelBase::causal : judged.rover > 0;
  const bool blocks = !none && judged.blocks > 0;
  const bool causal = none ? panel.base == PanelBase::causal : judged.causal > 0;
  const int rules = int{rover} + int{blocks} + int{causal};
  auto counted = [&](const std::string& what, std::uint64_t plans) {
    return rules > 1 ? fmt::format("{} ({} plans)", what, plans) : what;
  };
  std::vector<std::string> lines;
  for (std::size_t k = 0; k < panel.annotators.size(); ++k) {
    const auto& a = panel.annotators[k];
    std::vector<std::string> parts;
    if (rover) {
      std::string ties = "ties ∅";
      if (!a.judgement.tie_preference.empty()) {
        ties = "ties to ";
        for (std::size_t i = 0; i < a.judgement.tie_preference.size(); ++i)
          ties += (i ? ">" : "") + a.judgement.tie_preference[i];
      }
      parts.push_back(counted(fmt::format("{} distance, {} next, {}",
                                          a.judgement.distance == rover::RoverDistance::grid ? "grid" : "straight-line",
                                          a.judgement.next == rover::RoverNextGuess::optimal ? "optimal" : "greedy",
                                          ties),
                              judged.rover));
    }
    if (blocks) parts.push_back(counted("the blocks rule", judged.blocks));
    if (causal) {
      std::string what = "causal links";
      if (a.horizon) what += fmt::format(" (horizon {})", a.horizon);
      if (a.detours) what += ", detours ∅";
      if (a.switches) what += ", task switches ∅";
      parts.push_back(counted(what, judged.causal));
    }
    std::string line = fmt::format("{}: noise {:.2f}, lapses {:.2f}", k + 1, a.noise, a.lapses);
    for (std::size_t i = 0; i < parts.size(); ++i) line += (i ? "; " : ", ") + parts[i];
    lines.push_back(std::move(line));
  }
  return lines;
}

std::uint64_t identity_hash(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::vector<formats::StepLabel> majority_labels(const std::vector<std::vector<formats::StepLabel>>& annotators) {
  if (annotators.empty()) return {};
  const std::size_t steps = annotators.front().size();
  std::vector<formats::StepLabel> out(steps);
  auto vote = [&](std::size_t i, bool next) {
    std::map<std::string, unsigned> count;
    for (const auto& a : annotators) ++count[encode_label_set(next ? a[i].next : a[i].current)];
    unsigned best = 0, at_best = 0;
    std::string winner;
    for (const auto& [label, n] : count) {
      if (n > best) best = n, at_best = 1, winner = label;
      else if (n == best) ++at_best;
    }
    return at_best == 1 ? decode_label_set(winner) : std::vector<std::string>{};
  };
  for (std::size_t i = 0; i < steps; ++i) {
    out[i].current = i == 0 ? std::vector<std::string>{std::string(measures::kStartLabel)} : vote(i, false);
    out[i].next = vote(i, true);
  }
  return out;
}

void add_lapses_and_noise(std::vector<formats::StepLabel>& labels, const AnnotatorProfile& profile,
                          std::uint64_t record_seed, const std::vector<std::string>& tasks, bool noise_next) {
  std::mt19937_64 rng(record_seed);
  const std::uint64_t choices = tasks.size() + 1;  // the tasks and ∅
  auto draw = [&](std::uint64_t r) {
    return r == tasks.size() ? std::vector<std::string>{} : std::vector<std::string>{tasks[r]};
  };
  for (std::size_t i = 0; i < labels.size(); ++i) {
    // Five draws per action, always, so one action's outcome never shifts another's draws.
    const double lapse = unit(rng), noise_current = unit(rng);
    const std::uint64_t random_current = uniform_below(rng, choices);
    const double noise_next_draw = unit(rng);
    const std::uint64_t random_next = uniform_below(rng, choices);
    if (i >= 2 && lapse < profile.lapses) labels[i] = labels[i - 1];
    if (i >= 1 && noise_current < profile.noise) labels[i].current = draw(random_current);
    if (noise_next && noise_next_draw < profile.noise) labels[i].next = draw(random_next);
  }
}

}  // namespace explica::stages
