#include "stages/label.hpp"

#include <list>
#include <stdexcept>
#include <utility>

#include "stages/blocks/blocks_labeler.hpp"
#include "stages/ordered_parallel_map.hpp"
#include "stages/rover/rover_labeler.hpp"
#include "stages/rover/rover_multilabel.hpp"

namespace explica::stages {
namespace {

// Distance tables are kept for the kCachedLayouts layouts used last (each worker has its own
// labeler): the plans of one layout arrive together, and a table per layout ever seen made the
// stage's memory grow with the corpus (299 MB at 30,000 rover plans).
constexpr std::size_t kCachedLayouts = 8;

class RoverOracle final : public PlanLabeler {
 public:
  const std::string& name() const override { return name_; }
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override {
    try {
      const auto layout = rover::layout_of(plan.problem);
      return rover::label_rover_plan(layout, plan.actions, cache_for(layout.public_key()));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("plan '" + plan.plan_id + "': " + e.what());
    }
  }

 private:
  // One single-layout cache per public layout, most recently used first.
  rover::RoverDistanceCache& cache_for(const std::string& key) {
    for (auto it = caches_.begin(); it != caches_.end(); ++it) {
      if (it->first != key) continue;
      caches_.splice(caches_.begin(), caches_, it);
      return caches_.front().second;
    }
    if (caches_.size() >= kCachedLayouts) caches_.pop_back();
    caches_.emplace_front(std::piecewise_construct, std::forward_as_tuple(key), std::forward_as_tuple());
    return caches_.front().second;
  }

  std::string name_ = "rover-oracle";
  std::list<std::pair<std::string, rover::RoverDistanceCache>> caches_;
};

class BlocksUniformCostHuman final : public PlanLabeler {
 public:
  const std::string& name() const override { return name_; }
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override {
    try {
      // Bounded like the rover tables: start afresh once kCachedLayouts geometries are held.
      if (cache_.layouts_cached() >= kCachedLayouts) cache_ = blocks::BlocksDistanceCache();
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
  if (name == rover::kMultiLabelLabeler) return rover::make_multilabel_rover_labeler();
  if (name.rfind("import:", 0) == 0) return std::make_unique<ImportedLabels>(name.substr(7), parameters.imported);
  throw std::invalid_argument("unknown labeler '" + name + "' (rover-oracle, rover-multilabel, blocks-uniform-cost or import:<source>)");
}

std::vector<std::string> plan_labeler_names() {
  return {"rover-oracle", "rover-multilabel", "blocks-uniform-cost", "import:<source>"};
}

LabelSummary label(formats::RecordSource<formats::Plan>& plans, formats::RecordSink<formats::LabeledPlan>& out,
                   const LabelParameters& parameters) {
  // Plans without anything to label are counted and dropped before the workers see them.
  class LabelablePlans final : public formats::RecordSource<formats::Plan> {
   public:
    LabelablePlans(formats::RecordSource<formats::Plan>& in, const PlanLabeler& labeler, bool skip_without_labels,
                   LabelSummary& summary)
        : in_(in), labeler_(labeler), skip_without_labels_(skip_without_labels), summary_(summary) {}
    bool next(formats::Plan& plan) override {
      while (in_.next(plan)) {
        if (plan.status != "solved") {
          ++summary_.skipped_unsolved;
        } else if (skip_without_labels_ && !labeler_.has_labels_for(plan)) {
          ++summary_.skipped_without_labels;
        } else {
          return true;
        }
      }
      return false;
    }

   private:
    formats::RecordSource<formats::Plan>& in_;
    const PlanLabeler& labeler_;
    bool skip_without_labels_;
    LabelSummary& summary_;
  };
  const auto filter_labeler = make_plan_labeler(parameters);
  LabelSummary summary;
  LabelablePlans labelable(plans, *filter_labeler, parameters.skip_plans_without_imported_labels, summary);
  // Counts the records written (on the calling thread, where the ordered map emits them).
  class CountingSink final : public formats::RecordSink<formats::LabeledPlan> {
   public:
    CountingSink(formats::RecordSink<formats::LabeledPlan>& out, std::uint64_t& count) : out_(out), count_(count) {}
    void put(const formats::LabeledPlan& record) override {
      out_.put(record);
      ++count_;
    }
    void close() override { out_.close(); }

   private:
    formats::RecordSink<formats::LabeledPlan>& out_;
    std::uint64_t& count_;
  };
  CountingSink counted(out, summary.labeled);
  ordered_parallel_map_with_state(
      labelable, counted, parameters.threads, [&] { return make_plan_labeler(parameters); },
      [](std::unique_ptr<PlanLabeler>& labeler, formats::Plan& plan) {  // the job's own copy: moved out
        formats::LabeledPlan labeled;
        labeled.labels = labeler->label(plan);
        labeled.plan = std::move(plan);
        labeled.labeler = labeler->name();
        return labeled;
      });
  out.close();
  return summary;
}

}  // namespace explica::stages
