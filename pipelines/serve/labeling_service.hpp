#pragma once
// What `explica serve` does, without the HTTP: the plans to label, the annotators, their labels,
// and the rules a label must follow.  The HTTP routes (http_server.hpp) only translate requests
// into these calls and ServiceError into status codes, so the rules are tested without a socket.
//
// Every plan is offered to every annotator in the order of the plan file ("plan k of n");
// plans that are not "solved" have nothing to watch and are left out.  With another order
// (ServiceOptions::order, plan_order.hpp: uncertainty or random) the server instead chooses each
// annotator's next plan when they ask for it (session, finish), among the plans given to fewer
// than `overlap` annotators, journals the choice with its reason, and an annotator may open,
// label and finish only the plans given to them (409 otherwise); the summary lists those.  An annotator labels a
// plan step by step: step 0 is a_0 (current {START}, next chosen), step i >= 1 is a_i (current
// and next chosen from the domain's tasks, ∅ = an empty list).  A step may be relabeled until
// the annotator finishes the plan (every step labeled); a finished plan is closed for that
// annotator, since its line is in the label file.  A label is written to the journal (fsync)
// before the call returns; that is what "acknowledged" means.
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "crf/model.hpp"
#include "formats/json_view.hpp"
#include "formats/records.hpp"
#include "pipelines/serve/agreement.hpp"
#include "pipelines/serve/annotators.hpp"
#include "pipelines/serve/label_journal.hpp"
#include "pipelines/serve/plan_order.hpp"
#include "pipelines/serve/plan_views.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"

namespace explica::pipelines::serve {

// A refused request: the HTTP status and the message the page shows.
class ServiceError : public std::runtime_error {
 public:
  ServiceError(int status, const std::string& message) : std::runtime_error(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

struct ServiceOptions {
  std::filesystem::path labels;    // the label file; the journal is beside it (+ ".journal")
  std::vector<std::string> tasks;  // task names overriding the plans' own task sets (not rover, blocks)
  ViewKind view = ViewKind::automatic;
  bool label_sets = false;         // with `tasks`: labels are sets of them (a tasks file's labels: sets)
  // The CRF model of the explanation shown once a plan is finished (explica serve --model) and
  // what it was trained with; null: the explanation's causal part only.
  std::shared_ptr<const crf::Model> model;
  stages::FeatureTemplates templates;
  stages::LabelScheme scheme = stages::LabelScheme::Pair;
  // Which plan an annotator gets next (explica serve --order, --overlap, --retrain-*); the
  // uncertainty order ranks with `model` (version 0) and retrains it in the background.
  OrderOptions order;
};

std::filesystem::path journal_path_for(const std::filesystem::path& labels);

class LabelingService {
 public:
  // Replays the journal and completes the label file.  Throws std::invalid_argument for plans
  // that cannot be shown or a journal that does not belong to these plans, std::runtime_error
  // for files that cannot be opened.
  LabelingService(std::vector<formats::Plan> plans, ServiceOptions options);
  ~LabelingService();

  std::size_t plan_count() const { return plans_.size(); }
  // What the start found and mended: a torn last line cut from the journal or the label file
  // (formats/json_lines.hpp), one message each, naming the file.  `explica serve` prints them.
  const std::vector<std::string>& warnings() const { return warnings_; }

  // {"annotator", "token"}; 400 for a bad id, 409 for an id already taken.
  formats::Json join(const std::string& annotator);
  // The annotator a token belongs to; 401 otherwise.
  std::string authenticate(const std::string& token) const;

  // {"annotator", "plans", "finished", "position": {"plan", "step"}, "agreement"}: where to resume.
  // With an order other than file, also "order" and "given" (plans given to the annotator so
  // far), and the position is the annotator's open plan, or a new one chosen (and journaled)
  // now; position.plan = plans when none is left.
  formats::Json session(const std::string& annotator);
  // One plan as the page draws it, with the annotator's labels so far (a JSON text: the views
  // are rendered once at start).  404 for an index out of range.
  std::string plan(const std::string& annotator, std::size_t index) const;
  // Saves one step's label.  404 unknown plan; 400 step out of range, a task not among the
  // domain's, step 0's current other than {START}; 409 the plan is finished.
  formats::Json label(const std::string& annotator, const std::string& plan_id, std::size_t step,
                      const std::vector<std::string>& current, const std::vector<std::string>& next);
  // Closes the plan for the annotator and writes its line to the label file (first finisher).
  // 400 while a step has no label.  Finishing twice is no error.
  formats::Json finish(const std::string& annotator, const std::string& plan_id);
  // Plan `index` explained (stages/explanation.hpp's JSON, for the plan's public goal G) as
  // {"plan_id", "explanation"}.  404 for an index out of range, 409 until the annotator finished
  // the plan: shown earlier, the explanation would sway the labels it is meant to follow.
  std::string explanation(const std::string& annotator, std::size_t index) const;
  // Every plan with the annotator's progress and agreement (another order: the plans given to
  // the annotator, in the order given).
  formats::Json summary(const std::string& annotator) const;
  // The uncertainty or random order, or null for the file order (tests wait on its retraining).
  PlanOrder* order() { return order_.get(); }
  // The annotator's finished plans as a label file (JSON Lines), in plan order.
  std::string export_labels(const std::string& annotator) const;

 private:
  struct PlanEntry {
    std::string plan_id;
    std::size_t steps = 0;  // actions + 1
    std::vector<std::string> tasks;
    std::set<std::string> task_set;
    std::string view;  // rendered JSON
    formats::Problem problem;  // for the explanation
    std::vector<std::string> actions;
  };

  const PlanEntry& entry(const std::string& plan_id) const;
  void apply(const JournalEvent& e);
  formats::Json agreement_json(const Agreement& a) const;
  std::string label_file_line(const std::string& annotator, const PlanEntry& plan) const;
  bool finished(const std::string& annotator, const std::string& plan_id) const;
  // Another order than file: the annotator's open plan, else a new choice journaled as an
  // "assign" event; plans_.size() when none is left.  Under mutex_.
  std::size_t assign_next(const std::string& annotator);
  // Another order than file: 409 unless plan `index` was given to the annotator.  Under mutex_.
  void require_given(const std::string& annotator, std::size_t index) const;
  bool given_to(const std::string& annotator, std::size_t index) const;
  std::vector<formats::StepLabel> step_labels(const std::string& annotator, const std::string& plan_id) const;
  void journal_model(const ModelVersion& version);

  ServiceOptions options_;
  std::vector<PlanEntry> plans_;
  std::map<std::string, std::size_t> index_;  // plan_id -> position
  AnnotatorRegistry annotators_;
  std::map<std::string, PlanAnnotations> annotations_;            // plan_id -> annotator -> steps
  std::map<std::string, std::set<std::string>> finished_;         // annotator -> plan ids
  std::set<std::string> in_label_file_;
  std::unique_ptr<AppendOnlyFile> journal_, label_file_;
  std::vector<std::string> warnings_;
  std::map<std::string, std::vector<std::size_t>> given_;  // annotator -> plans given, in order (not file order)
  std::vector<unsigned> given_count_;                      // per plan: annotators it was given to
  std::uint64_t last_model_version_ = 0;                   // the journal's last "model" version
  mutable std::mutex mutex_;
  // Last: destroyed first, so its retraining thread stops before the journal and mutex it writes with.
  std::unique_ptr<PlanOrder> order_;
};

}  // namespace explica::pipelines::serve
