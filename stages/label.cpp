#include "stages/label.hpp"

#include <stdexcept>

#include "stages/blocks/blocks_labeler.hpp"
#include "stages/rover/rover_labeler.hpp"

namespace explica::stages {
namespace {

class RoverOracle final : public PlanLabeler {
 public:
  const std::string& name() const override { return name_; }
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override {
    try {
      return rover::label_rover_plan(rover::layout_of(plan.problem), plan.actions, cache_);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("plan '" + plan.plan_id + "': " + e.what());
    }
  }

 private:
  std::string name_ = "rover-oracle";
  rover::RoverDistanceCache cache_;
};

class BlocksUniformCostHuman final : public PlanLabeler {
 public:
  const std::string& name() const override { return name_; }
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override {
    try {
      return blocks::label_blocks_plan(blocks::layout_of(plan.problem), plan.actions, cache_);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("plan '" + plan.plan_id + "': " + e.what());
    }
  }

 private:
  std::string name_ = "blocks-uniform-cost";
  blocks::BlocksDistanceCache cache_;
};

class ImportedLabels final : public PlanLabeler {
 public:
  ImportedLabels(std::string source, const std::map<std::string, std::vector<formats::StepLabel>>& labels)
      : name_("human:" + std::move(source)), labels_(labels) {}
  const std::string& name() const override { return name_; }
  bool has_labels_for(const formats::Plan& plan) const override { return labels_.count(plan.plan_id) != 0; }
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override {
    const auto it = labels_.find(plan.plan_id);
    if (it == labels_.end()) throw std::invalid_argument("no imported labels for plan '" + plan.plan_id + "'");
    if (it->second.size() != plan.actions.size() + 1)
      throw std::invalid_argument("plan '" + plan.plan_id + "' has " + std::to_string(plan.actions.size()) +
                                  " actions but " + std::to_string(it->second.size()) +
                                  " imported labels (expected actions + 1, entry 0 for START)");
    return it->second;
  }

 private:
  std::string name_;
  const std::map<std::string, std::vector<formats::StepLabel>>& labels_;
};

}  // namespace

std::unique_ptr<PlanLabeler> make_plan_labeler(const LabelParameters& parameters) {
  const std::string& name = parameters.labeler;
  if (name == "rover-oracle") return std::make_unique<RoverOracle>();
  if (name == "blocks-uniform-cost") return std::make_unique<BlocksUniformCostHuman>();
  if (name.rfind("import:", 0) == 0) return std::make_unique<ImportedLabels>(name.substr(7), parameters.imported);
  throw std::invalid_argument("unknown labeler '" + name + "' (rover-oracle, blocks-uniform-cost or import:<source>)");
}

std::vector<std::string> plan_labeler_names() { return {"rover-oracle", "blocks-uniform-cost", "import:<source>"}; }

LabelSummary label(formats::RecordSource<formats::Plan>& plans, formats::RecordSink<formats::LabeledPlan>& out,
                   const LabelParameters& parameters) {
  auto labeler = make_plan_labeler(parameters);
  LabelSummary summary;
  formats::LabeledPlan labeled;
  while (plans.next(labeled.plan)) {
    if (labeled.plan.status != "solved") {
      ++summary.skipped_unsolved;
      continue;
    }
    if (parameters.skip_plans_without_imported_labels && !labeler->has_labels_for(labeled.plan)) {
      ++summary.skipped_without_labels;
      continue;
    }
    labeled.labels = labeler->label(labeled.plan);
    labeled.labeler = labeler->name();
    out.put(labeled);
    ++summary.labeled;
  }
  out.close();
  return summary;
}

}  // namespace explica::stages
