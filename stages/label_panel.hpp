#pragma once
// Simulated annotator panels: experiments that can fail.  The exact labelers (rover-oracle,
// blocks-uniform-cost) are one idealized person whose rule the "ours" feature templates compute,
// so a model trained on them predicts the truth by construction.  A panel is several simulated
// people, each with its own seeded deviations from that rule; the ground truth of a plan is the
// panel's mean (stages/measures/panel_truth.hpp) and the CRF learns from every annotator's
// sequence or from their majority vote.
//
// The rules, per annotator k (parameters for all annotators or one value per annotator):
//  1. Judgement (rover plans; stages/rover/rover_labeler.hpp, RoverJudgement):
//     distance  grid | straight_line   which target a move approaches and which is closest;
//     next      optimal | greedy       the next task after the current one is done (the exact
//                                      labeler's rule) or the nearest target from where the rover
//                                      stands now;
//     tie_break none | T1>T2>T3        a tie between tasks gives ∅, or the most preferred task.
//     Blocks plans (blocks-uniform-cost) have no distance, next or tie to judge: the panel uses
//     the exact blocks labeler and only rules 2 and 3; other settings there are an error.
//     Any other domain (or every plan, with base = causal): the annotators judge with the causal
//     labeler (stages/causal_labeler.hpp), which has no distance, next guess or tie to vary, so
//     those rover settings are not used there (the defaults fit every domain).  An action that
//     serves no atom of G is ∅ for every annotator (the causal labeler's own rule); on top of it
//     each annotator may deviate as people watching plans do (issue 31; causal_labeler.hpp's
//     CausalReading):
//       horizon h  an action whose causal chain to the nearest atom of G has more than h links is
//                  ∅ (the watcher does not follow long chains: a truck driving off to fetch a
//                  package it will carry two legs later); 0 = follow every chain;
//       detours    an action undone before anything used it, or inside a loop of states (there
//                  and back again), is ∅;
//       switches   an action that turns to another task while the one the watcher saw started is
//                  unfinished is ∅ (one task at a time: gripper's FF plan picking ball 2 before
//                  ball 1 is delivered).
//     The next labels follow the deviated current labels.  The annotators also differ by rules
//     2 and 3, the noise drawing from the plan's task set (stages/task_set.hpp) and noising next
//     labels too.
//  2. Lapses, probability q per action a_i, i >= 2: the annotator was not watching and repeats
//     the (current, next) labels it wrote for a_{i-1}.  a_1 is always watched (nothing to repeat).
//  3. Noise, probability p, drawn independently for the current label of each a_i (i >= 1) and
//     for the next label of each a_i (i >= 0; rover only, the blocks study labels no next task):
//     the label is replaced by a uniform draw from T ∪ {∅} (rover T = COLLECT, STORE, OBSERVE;
//     blocks T = BUILD-TOWER) — a random or empty label; the draw may equal the true one.
//     a_0's current label stays START.
//  Order: judge, then lapses, then noise (a repeated label may itself be noised).
// Randomness: annotator k's seed is derived_seed(seed, k); the draws for one plan come from an
// mt19937_64 seeded with derived_seed(annotator seed, FNV-1a(plan_id)), five draws per action in
// a fixed order whatever the labels are.  The labels of a plan depend on its identity only, not
// on its position in the stream, so shards and thread counts give the same bytes.
//
// Output (parameter sequences = each | majority):
//  - each: one LabeledPlan per annotator (labeler "panel:k", k = 1..n, same plan_id), in order;
//    for training sets.  Do not score these: score would see each plan n times.
//  - majority: one LabeledPlan per plan (labeler "panel") whose labels are, per action, the
//    plurality of the annotators' current labels and, separately, of their next labels; no
//    strict plurality (e.g. three different labels) gives ∅ — the panel does not agree on a task.
//  Either way every record carries all annotators' sequences in the "panel.labels" attribute,
//  from which score takes θ*, β* as the panel mean, and the agreement report its Fleiss' κ.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "formats/records.hpp"
#include "stages/rover/rover_labeler.hpp"

namespace explica::stages {

struct AnnotatorProfile {
  double noise = 0;   // p
  double lapses = 0;  // q
  rover::RoverJudgement judgement;
  std::size_t horizon = 0;  // causal judgement: longest chain followed (0 = all)
  bool detours = false;     // causal judgement: detours are ∅
  bool switches = false;    // causal judgement: task switches are ∅
};

enum class PanelTraining { each, majority };

// Whose judgement the annotators deviate from: automatic = the exact labeler of the plan's
// domain (rover, blocks) and the causal labeler for any other; causal = the causal labeler for
// every plan.
enum class PanelBase { automatic, causal };

struct PanelParameters {
  std::vector<AnnotatorProfile> annotators;
  std::uint64_t seed = 0;
  PanelTraining training = PanelTraining::each;
  PanelBase base = PanelBase::automatic;
};

// Which rule the annotators judged a plan by (PanelBase and the plan's domain decide it), and how
// many plans of a run each rule judged: the log describes the settings of the rules used only
// (a causal-links panel on gripper has no grid distance to report).
enum class PanelJudgement { rover, blocks, causal };
struct PanelJudgementCounts {
  std::uint64_t rover = 0, blocks = 0, causal = 0;
};

// From the label stage's text parameters: each of noise, lapses, distance, next, tie_break,
// horizon, detours, switches is one value for all annotators or a comma-separated list, one per annotator
// (a shorter list repeats).  horizon: a whole number of links (0 = none); detours, switches:
// true | false.  distance: grid |
// straight; next: optimal | greedy; tie_break: none | a '>'-separated task order (OBSERVE>COLLECT).
// sequences: each | majority (the Output rules above); base: auto | causal (PanelBase).  Throws
// std::invalid_argument naming the parameter and the value.
PanelParameters parse_panel_parameters(unsigned annotators, std::uint64_t seed, const std::string& noise,
                                       const std::string& lapses, const std::string& distance,
                                       const std::string& next, const std::string& tie_break,
                                       const std::string& sequences, const std::string& base = "auto",
                                       const std::string& horizon = "0", const std::string& detours = "false",
                                       const std::string& switches = "false");

// The realistic panel the figure pipelines use (and the label stage's defaults): three annotators,
// seed 1, noise 0.1 each, no lapses, the third judging by straight-line distance, optimal next
// guesses, ties ∅, sequences each.
PanelParameters default_panel();

// One line per annotator, for logs and reports, naming the settings of the rules that judged
// plans (all of them when `judged` counts none): "1: noise 0.10, lapses 0.00, grid distance,
// optimal next, ties ∅"; "1: noise 0.10, lapses 0.00, causal links"; with several rules used,
// each with its plan count.
std::vector<std::string> describe_panel(const PanelParameters& panel, const PanelJudgementCounts& judged = {});

// FNV-1a 64 of the text: a record identity that does not depend on stream order.
std::uint64_t identity_hash(const std::string& text);

// Per action, the plurality of the annotators' current labels and of their next labels; ∅
// without a strict plurality.  a_0's current is START.
std::vector<formats::StepLabel> majority_labels(const std::vector<std::vector<formats::StepLabel>>& annotators);

// Applies rules 2 and 3 to one annotator's judged labels (exposed for tests).
void add_lapses_and_noise(std::vector<formats::StepLabel>& labels, const AnnotatorProfile& profile,
                          std::uint64_t record_seed, const std::vector<std::string>& tasks, bool noise_next);

}  // namespace explica::stages
