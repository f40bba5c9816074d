#pragma once
// Which plan `explica serve` shows an annotator next (--order).
//
//   file         every annotator gets every plan, in the plan file's order (the default, and what
//                a study needs when the order itself must not vary: see docs/labeling.md).  Not
//                handled here: LabelingService keeps its file-order rules unchanged.
//   uncertainty  the plan the current model is least sure of (stages/label_uncertainty.hpp: φ =
//                token entropy, least confidence or margin, times the density weight), among the
//                plans fewer than `overlap` annotators were given and this annotator was not.
//   random       a seeded random order (the same permutation for every annotator), with the
//                same overlap rule: the control condition of a study.
//
// The model: version 0 is the --model file; a background thread retrains it from the labels
// collected so far (every finished plan's labels, one sequence per annotator who finished it)
// after every `retrain_every` finished plans, or `retrain_seconds` after the last training when
// labels arrived since, whichever comes first (0 turns either trigger off).  Training runs
// outside every lock: annotators are never blocked by it; until a new version is installed the
// ranking of the version before is used.  Retrained versions count up (1, 2, ...); the service
// journals each (label_journal.hpp, "model" events) and every choice with its score and version
// ("assign" events).  Retraining starts from the current model's weights (crf::train's
// `initial`) with the trainer options the --model file records (c1, c2, features).  A training
// that fails (e.g. labels the scheme cannot encode) leaves the current version in use and is
// reported through the same callback, with its message.
//
// Thread safety: every public member may be called from any thread.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "crf/dataset.hpp"
#include "crf/model.hpp"
#include "crf/trainer.hpp"
#include "formats/records.hpp"
#include "stages/label_encoding.hpp"
#include "stages/label_uncertainty.hpp"
#include "stages/plan_features.hpp"

namespace explica::pipelines::serve {

enum class OrderKind { file, uncertainty, random };

// "file" | "uncertainty" | "random"; throws std::invalid_argument.
OrderKind parse_order_kind(const std::string& name);
std::string order_kind_name(OrderKind kind);

struct OrderOptions {
  OrderKind kind = OrderKind::file;
  stages::UncertaintyMeasure measure = stages::UncertaintyMeasure::entropy;
  double density_beta = 1;       // 0: uncertainty alone
  unsigned overlap = 1;          // annotators a plan may be given to
  unsigned retrain_every = 5;    // finished plans between trainings; 0: not by count
  double retrain_seconds = 300;  // after the last training, if labels arrived; 0: not by time
  std::uint64_t seed = 1;        // of the random order
  crf::TrainerOptions trainer;   // for retraining
};

// Why a plan was chosen: what the journal's "assign" event records.
struct PlanChoice {
  std::size_t plan = 0;    // index in the service's plans
  std::string strategy;    // uncertainty's measure ("entropy", ...) or "random"
  double score = 0;        // uncertainty x density^β; random: the plan's position in the permutation
  double uncertainty = 0;  // φ (uncertainty only)
  double density = 1;      // (uncertainty only)
  std::uint64_t model_version = 0;
};

// A retraining's outcome, for the journal's "model" event.
struct ModelVersion {
  std::uint64_t version = 0;  // 0 with a non-empty error: the training failed
  std::uint64_t sequences = 0;
  std::uint64_t plans = 0;    // distinct plans among the sequences
  std::string error;
};

class PlanOrder {
 public:
  // `plans` are the service's (solved, in its order); `model`, with its templates and scheme, is
  // version 0 (required for uncertainty, unused by random).  The plans are featurized and, for
  // uncertainty, ranked here, before the constructor returns: the first choice already follows
  // the model.  `on_model` is called from the retraining thread after each training, without
  // this object's lock held.  Throws std::invalid_argument for a plan that cannot be featurized.
  PlanOrder(const std::vector<formats::Plan>& plans, OrderOptions options, std::shared_ptr<const crf::Model> model,
            stages::FeatureTemplates templates, stages::LabelScheme scheme,
            std::function<void(const ModelVersion&)> on_model);
  ~PlanOrder();  // stops and joins the retraining thread
  PlanOrder(const PlanOrder&) = delete;
  PlanOrder& operator=(const PlanOrder&) = delete;

  const OrderOptions& options() const { return options_; }

  // The best of the plans whose `eligible` entry is true; nullopt when none is.
  std::optional<PlanChoice> choose(const std::vector<char>& eligible) const;
  // One annotator's finished labels of plan `plan` (a_0 .. a_N), for the next training.
  void add_labels(std::size_t plan, std::vector<formats::StepLabel> labels);
  // Starts the retraining thread (uncertainty only; after the journal replayed).  Versions it
  // makes count up from `last_version` + 1 (the journal's last).  Trains at once when labels
  // were added before and a trigger is on, so a restarted server catches up.
  void start(std::uint64_t last_version);
  std::uint64_t model_version() const;
  // Blocks until no training is pending or running (tests; never the request path).
  void wait_until_idle() const;

 private:
  struct Ranking {
    std::vector<stages::RankedPlan> by_plan;  // index = plan
    std::uint64_t version = 0;
  };
  Ranking rank(const crf::Model& model, std::uint64_t version) const;
  void retrain_loop();
  bool triggered() const;  // under mutex_

  OrderOptions options_;
  stages::LabelScheme scheme_;
  std::vector<std::vector<formats::FeatureItem>> items_;  // per plan, unlabeled
  crf::Dataset pool_;                                     // the plans' attributes, for ranking
  std::vector<double> density_;
  std::vector<std::size_t> random_position_;              // per plan
  std::function<void(const ModelVersion&)> on_model_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::shared_ptr<const crf::Model> model_;
  Ranking ranking_;
  std::vector<std::pair<std::size_t, std::vector<formats::StepLabel>>> labeled_;
  std::size_t pending_ = 0;  // labels added since the last training started
  bool training_ = false, stop_ = false, started_ = false;
  std::uint64_t next_version_ = 1;
  std::chrono::steady_clock::time_point last_training_;
  std::thread thread_;
};

}  // namespace explica::pipelines::serve
