#pragma once
// Plan explicability θ and predictability β: functions of a plan's label sequence (paper §III,
// Defs. 1 and 2).  Labels are sets of task names (formats::StepLabel), so the multi-label case
// L = 2^T is representable; Eq. 6 and Eq. 7 below are the single-label defaults and other F_θ,
// F_β plug in behind the same two interfaces.
//
// The sequence is <a_0 .. a_N>: entry 0 is the null START action, N = labels.size() - 1.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"

namespace explica::stages::measures {

inline constexpr std::string_view kStartLabel = "START";

// F_θ : L_π -> [0, 1], 1 the most explicable.
class ExplicabilityMeasure {
 public:
  virtual ~ExplicabilityMeasure() = default;
  virtual std::string_view name() const = 0;
  virtual double operator()(const std::vector<formats::StepLabel>& labels) const = 0;
};

// F_β : L²_π -> [0, 1], 1 the most predictable.
class PredictabilityMeasure {
 public:
  virtual ~PredictabilityMeasure() = default;
  virtual std::string_view name() const = 0;
  virtual double operator()(const std::vector<formats::StepLabel>& labels) const = 0;
};

// Eq. 6: θ = |{ i in 1..N : L(a_i) ≠ ∅ }| / N.  A multi-label action counts once.
// N = 0 (no real action): θ = 1 — nothing the robot did is inexplicable; never 0/0.
class EquationSixExplicability final : public ExplicabilityMeasure {
 public:
  std::string_view name() const override { return "eq6"; }
  double operator()(const std::vector<formats::StepLabel>& labels) const override;
};

// Eq. 7: β = |{ i in 0..N : |L(a_i)| = 1 and (L²(a_i) = L(a_j) or L²(a_k) = ∅ for all k ≥ i) }| / (N+1),
// a_j the first action after a_i whose current label differs from L(a_i), else a_N.
// Decisions where the paper is silent (tested in tests/stages/measures_test.cpp):
//  - L(a_0) is {START} by definition, whatever entry 0 stores (imported files may leave it empty).
//  - Labels compare as sets: order and repeats inside a label do not matter.
//  - The formula is taken literally: L²(a_i) = ∅ equals an inexplicable L(a_j) = ∅, and for
//    i = N (no later action) a_j is a_N itself.
//  - N = 0: β = 1, like θ.
class EquationSevenPredictability final : public PredictabilityMeasure {
 public:
  std::string_view name() const override { return "eq7"; }
  double operator()(const std::vector<formats::StepLabel>& labels) const override;
};

// Eq. 7 for multi-label actions (paper §III: L = 2^T; "Eqs. (6) and (7) can be extended to more
// complex forms when multiple task labels are used").  A set label serves each of its tasks:
//   β = |{ i in 0..N : L(a_i) ≠ ∅ and (L²(a_i) ~ L(a_j) or L²(a_k) = ∅ for all k ≥ i) }| / (N+1),
//   X ~ Y  when X = Y, or X and Y share a task,
// a_j as in Eq. 7 (the first later action whose current label differs as a set, else a_N).
//  - |L(a_i)| = 1 becomes L(a_i) ≠ ∅: an action serving {C, O} is interpretable, as one serving
//    {C} is; Eq. 7 taken literally would call every multi-label action unpredictable.
//  - A next label of several tasks lists the candidates the person expects (the paper's
//    reading); it is right when the task(s) the robot turns to include one of them.  X = Y keeps
//    Eq. 7's literal match of ∅ with an inexplicable a_j.
//  - On labels of at most one task each it equals Eq. 7 exactly (tests/stages/multilabel_test.cpp).
// Explicability needs no extension: Eq. 6 counts an action with a set label once, as explicable
// (it serves at least one task); serving two tasks does not make it "twice explicable", and θ
// stays in [0, 1].
class SetLabelPredictability final : public PredictabilityMeasure {
 public:
  std::string_view name() const override { return "eq7-sets"; }
  double operator()(const std::vector<formats::StepLabel>& labels) const override;
};

// By name: "eq6" / "eq7" / "eq7-sets" ("default" = eq6, eq7).  Throws std::invalid_argument for an unknown name.
std::unique_ptr<ExplicabilityMeasure> make_explicability_measure(std::string_view name);
std::unique_ptr<PredictabilityMeasure> make_predictability_measure(std::string_view name);
std::vector<std::string> explicability_measure_names();
std::vector<std::string> predictability_measure_names();

// The paper's defaults, for callers that need no choice.
double explicability(const std::vector<formats::StepLabel>& labels);
double predictability(const std::vector<formats::StepLabel>& labels);

}  // namespace explica::stages::measures
