#include "stages/label.hpp"

#include "planner/pddl/model.hpp"

#include <list>
#include <stdexcept>
#include <utility>

#include "stages/blocks/blocks_labeler.hpp"
#include "stages/causal_labeler.hpp"
#include "stages/task_cache.hpp"
#include "stages/task_set.hpp"
#include "stages/ordered_parallel_map.hpp"
#include "stages/portable_random.hpp"
#include "stages/blocks/blocks_world.hpp"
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
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override { return label(plan, {}); }
  // The plan judged by a person who deviates from the exact rule (a panel's annotator).
  std::vector<formats::StepLabel> label(const formats::Plan& plan, const rover::RoverJudgement& judgement) {
    try {
      const auto layout = rover::layout_of(plan.problem);
      return rover::label_rover_plan(layout, plan.actions, cache_for(layout.public_key()), judgement);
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

// The causal simulated human on any domain, with the grounded tasks of the last problems kept.
class CausalHuman final : public PlanLabeler {
 public:
  const std::string& name() const override { return name_; }
  std::vector<formats::StepLabel> label(const formats::Plan& plan) override {
    return causal_labels(*task_of(plan), plan, task_set_of(plan.problem));
  }
  // What the panel's deviations start from (causal_labeler.hpp).
  CausalReading read(const formats::Plan& plan) { return causal_reading(*task_of(plan), plan, task_set_of(plan.problem)); }

 private:
  std::shared_ptr<const planner::Task> task_of(const formats::Plan& plan) {
    try {
      return tasks_.get(plan.problem);
    } catch (const std::exception& e) {
      throw std::invalid_argument("plan '" + plan.plan_id + "': " + e.what());
    }
  }
  std::string name_{kCausalLabeler};
  TaskCache tasks_{4};
};

bool has_attribute(const formats::Problem& problem, std::string_view key) {
  for (const auto& kv : problem.attributes)
    if (kv.key == key) return true;
  return false;
}

// The rule a panel judges this plan by (stages/label_panel.hpp): the causal labeler when the
// panel's base says so or the plan is neither a rover nor a blocks plan.
PanelJudgement panel_judgement(const PanelParameters& panel, const formats::Problem& problem) {
  const bool rover = has_attribute(problem, rover::kLayoutAttribute);
  const bool blocks = has_attribute(problem, blocks::kLayoutAttribute) && !rover;
  if (panel.base == PanelBase::causal || (!rover && !blocks)) return PanelJudgement::causal;
  return rover ? PanelJudgement::rover : PanelJudgement::blocks;
}

bool is_exact_judgement(const rover::RoverJudgement& j) {
  return j.distance == rover::RoverDistance::grid && j.next == rover::RoverNextGuess::optimal &&
         j.tie_preference.empty();
}

// The simulated annotator panel (rules in stages/label_panel.hpp).
class PanelLabeler final : public PlanLabeler {
 public:
  explicit PanelLabeler(PanelParameters panel) : panel_(std::move(panel)) {
    for (std::size_t k = 0; k < panel_.annotators.size(); ++k)
      annotator_seeds_.push_back(derived_seed(panel_.seed, k));
  }
  const std::string& name() const override { return name_; }

  std::vector<std::vector<formats::StepLabel>> annotate(const formats::Plan& plan) {
    const PanelJudgement judgement = panel_judgement(panel_, plan.problem);
    const bool blocks = judgement == PanelJudgement::blocks;
    const bool causal = judgement == PanelJudgement::causal;
    CausalReading causal_read;
    std::vector<std::string> causal_tasks;
    if (causal) {
      causal_read = causal_.read(plan);  // one reading; each annotator deviates from it (horizon, detours)
      causal_tasks = task_set_of(plan.problem).names;
    }
    const std::uint64_t identity = identity_hash(plan.plan_id);
    std::vector<std::vector<formats::StepLabel>> out;
    for (std::size_t k = 0; k < panel_.annotators.size(); ++k) {
      const AnnotatorProfile& a = panel_.annotators[k];
      std::vector<formats::StepLabel> labels;
      if (causal) {
        labels = deviated_labels(causal_read, a.horizon, a.detours, a.switches);
      } else if (blocks) {
        if (!is_exact_judgement(a.judgement))
          throw std::invalid_argument("plan '" + plan.plan_id + "': annotator " + std::to_string(k + 1) +
                                      ": a blocks plan has no distance, next task or tie to judge (use noise and "
                                      "lapses only)");
        labels = blocks_.label(plan);
      } else {
        labels = rover_.label(plan, a.judgement);
      }
      add_lapses_and_noise(labels, a, derived_seed(annotator_seeds_[k], identity),
                           causal   ? causal_tasks
                           : blocks ? std::vector<std::string>{std::string(blocks::kBuildTower)}
                                    : rover::rover_tasks(),
                           /*noise_next=*/causal || !blocks);
      out.push_back(std::move(labels));
    }
    return out;
  }

  std::vector<formats::StepLabel> label(const formats::Plan& plan) override { return majority_labels(annotate(plan)); }

  std::vector<formats::LabeledPlan> label_records(formats::Plan plan) override {
    const auto panel = annotate(plan);
    plan.problem.attributes.push_back({std::string(measures::kPanelLabelsAttribute), measures::encode_panel_labels(panel)});
    std::vector<formats::LabeledPlan> records;
    if (panel_.training == PanelTraining::majority) {
      formats::LabeledPlan lp;
      lp.labels = majority_labels(panel);
      lp.plan = std::move(plan);
      lp.labeler = name_;
      records.push_back(std::move(lp));
      return records;
    }
    for (std::size_t k = 0; k < panel.size(); ++k) {
      formats::LabeledPlan lp;
      lp.plan = plan;
      lp.labels = panel[k];
      lp.labeler = name_ + ":" + std::to_string(k + 1);
      records.push_back(std::move(lp));
    }
    return records;
  }

 private:
  std::string name_ = "panel";
  PanelParameters panel_;
  std::vector<std::uint64_t> annotator_seeds_;
  RoverOracle rover_;
  BlocksUniformCostHuman blocks_;
  CausalHuman causal_;
};

std::string task_names(const TaskSet& tasks) {
  std::string text;
  for (const auto& t : tasks.names) text += (text.empty() ? "" : ", ") + t;
  return text;
}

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
    // Every task named must be one of the plan's task set (stages/task_set.hpp); START only at a_0.
    const TaskSet tasks = task_set_of(plan.problem);
    for (std::size_t i = 0; i < it->second.size(); ++i)
      for (const auto* set : {&it->second[i].current, &it->second[i].next})
        for (const auto& task : *set)
          if (!tasks.contains(task) && !(i == 0 && set == &it->second[i].current && task == measures::kStartLabel))
            throw std::invalid_argument("plan '" + plan.plan_id + "' step " + std::to_string(i) + ": task '" + task +
                                        "' is not one of the domain's tasks (" + task_names(tasks) + ")");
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
  if (name == kCausalLabeler) return std::make_unique<CausalHuman>();
  if (name == "panel") {
    // No annotators given (e.g. `explica label --labeler panel`): the realistic default panel.
    return std::make_unique<PanelLabeler>(parameters.panel.annotators.empty() ? default_panel() : parameters.panel);
  }
  if (name == rover::kMultiLabelLabeler) return rover::make_multilabel_rover_labeler();
  if (name.rfind("import:", 0) == 0) return std::make_unique<ImportedLabels>(name.substr(7), parameters.imported);
  throw std::invalid_argument(
      "unknown labeler '" + name +
      "' (rover-oracle, rover-multilabel, blocks-uniform-cost, causal, panel or import:<source>)");
}

std::vector<std::string> plan_labeler_names() {
  return {"rover-oracle", "rover-multilabel", "blocks-uniform-cost", std::string(kCausalLabeler), "panel",
          "import:<source>"};
}

LabelSummary label(formats::RecordSource<formats::Plan>& plans, formats::RecordSink<formats::LabeledPlan>& out,
                   const LabelParameters& parameters) {
  // Plans without anything to label are counted and dropped before the workers see them.
  class LabelablePlans final : public formats::RecordSource<formats::Plan> {
   public:
    LabelablePlans(formats::RecordSource<formats::Plan>& in, const PlanLabeler& labeler, bool skip_without_labels,
                   const LabelParameters& parameters, LabelSummary& summary)
        : in_(in), labeler_(labeler), skip_without_labels_(skip_without_labels), parameters_(parameters),
          summary_(summary) {}
    bool next(formats::Plan& plan) override {
      while (in_.next(plan)) {
        if (!parameters_.tasks.empty()) {
          attach_task_set(plan.problem, parameters_.tasks, parameters_.tasks_source);
          check_tasks_against_domain(plan);
        }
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
    // The tasks text against each domain met (stages/task_set.hpp check_task_set): an unknown
    // predicate, a wrong arity or a $k past the atom's end is an error at the tasks file's line.
    void check_tasks_against_domain(const formats::Plan& plan) {
      if (plan.problem.domain_pddl == checked_domain_) return;
      planner::Domain domain;
      try {
        domain = planner::parse_domain(plan.problem.domain_pddl, plan.problem.problem_id + "/domain.pddl");
      } catch (const std::exception& e) {
        throw std::invalid_argument("plan " + plan.plan_id + ": " + e.what());
      }
      check_task_set(parse_task_set(parameters_.tasks, parameters_.tasks_source), domain);
      checked_domain_ = plan.problem.domain_pddl;
    }
    std::string checked_domain_;
    formats::RecordSource<formats::Plan>& in_;
    const PlanLabeler& labeler_;
    bool skip_without_labels_;
    const LabelParameters& parameters_;
    LabelSummary& summary_;
  };
  const auto filter_labeler = make_plan_labeler(parameters);
  LabelSummary summary;
  if (!parameters.tasks.empty()) parse_task_set(parameters.tasks, parameters.tasks_source);  // bad text: before any work
  LabelablePlans labelable(plans, *filter_labeler, parameters.skip_plans_without_imported_labels, parameters, summary);
  // Writes each plan's records (one, or one per annotator) and counts them; adds a panel's labels
  // to the agreement.  On the calling thread, where the ordered map emits in input order.
  struct Labeled {
    std::vector<formats::LabeledPlan> records;
  };
  class FlatteningSink final : public formats::RecordSink<Labeled> {
   public:
    FlatteningSink(formats::RecordSink<formats::LabeledPlan>& out, LabelSummary& summary, PanelParameters panel)
        : out_(out), summary_(summary), panel_(std::move(panel)) {}
    void put(const Labeled& labeled) override {
      ++summary_.labeled;
      for (const auto& record : labeled.records) {
        out_.put(record);
        ++summary_.records;
      }
      if (!labeled.records.empty() && labeled.records.front().labeler.rfind("panel", 0) == 0) {
        const formats::Problem& problem = labeled.records.front().plan.problem;
        summary_.agreement.add(measures::panel_labels_of(problem));
        switch (panel_judgement(panel_, problem)) {
          case PanelJudgement::rover: ++summary_.judged.rover; break;
          case PanelJudgement::blocks: ++summary_.judged.blocks; break;
          case PanelJudgement::causal: ++summary_.judged.causal; break;
        }
      }
    }
    void close() override { out_.close(); }

   private:
    formats::RecordSink<formats::LabeledPlan>& out_;
    LabelSummary& summary_;
    PanelParameters panel_;
  };
  FlatteningSink flattened(out, summary, parameters.panel.annotators.empty() ? default_panel() : parameters.panel);
  ordered_parallel_map_with_state(
      labelable, flattened, parameters.threads, [&] { return make_plan_labeler(parameters); },
      [](std::unique_ptr<PlanLabeler>& labeler, formats::Plan& plan) {  // the job's own copy: moved out
        return Labeled{labeler->label_records(std::move(plan))};
      });
  out.close();
  return summary;
}

}  // namespace explica::stages
