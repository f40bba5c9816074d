#pragma once
// The typed records that stages exchange.  Each top-level type has a schema version; change a
// type's fields and you must bump its version (the schema hash changes either way, and readers
// refuse a file whose hash they do not know).  A new top-level type joins the one list of
// stages/record_types.hpp; the optional traits (made_by_users, action_labels, action_names) are
// formats/record_registry.hpp's.
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace explica::formats {

inline constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();

struct KeyValue {
  static constexpr std::string_view type_name = "KeyValue";
  std::string key;
  std::string value;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("key", self.key);
    v("value", self.value);
  }
};

// A planning task as the robot sees it, with the human's view of its goal kept apart.
struct Problem {
  static constexpr std::string_view type_name = "Problem";
  static constexpr std::uint32_t schema_version = 1;
  static constexpr bool made_by_users = true;  // (these traits: formats/record_registry.hpp)
  std::string problem_id;                // unique within a corpus
  std::string group_id;                  // source problem: name permutations share it (grouped CV)
  std::string domain_name;
  std::string domain_pddl;
  std::string problem_pddl;              // the robot's task: goal G' = public + hidden goals
  std::vector<std::string> public_goal;  // G, the goal the human knows, as ground atoms "(p a b)"
  std::vector<std::string> hidden_goal;  // G' minus G
  std::uint64_t seed = 0;
  std::vector<KeyValue> attributes;      // generator parameters, candidate set, ...
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("problem_id", self.problem_id);
    v("group_id", self.group_id);
    v("domain_name", self.domain_name);
    v("domain_pddl", self.domain_pddl);
    v("problem_pddl", self.problem_pddl);
    v("public_goal", self.public_goal);
    v("hidden_goal", self.hidden_goal);
    v("seed", self.seed);
    v("attributes", self.attributes);
  }
};

struct SearchStatistics {
  static constexpr std::string_view type_name = "SearchStatistics";
  double wall_seconds = 0;  // excluded from content equality checks by callers that need bytes
  std::uint64_t expansions = 0;
  std::uint64_t evaluations = 0;
  std::uint64_t generated = 0;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("wall_seconds", self.wall_seconds);
    v("expansions", self.expansions);
    v("evaluations", self.evaluations);
    v("generated", self.generated);
  }
};

struct Plan {
  static constexpr std::string_view type_name = "Plan";
  static constexpr std::uint32_t schema_version = 1;
  static constexpr bool made_by_users = true;
  static constexpr std::string_view action_names = "/actions";
  std::string plan_id;
  Problem problem;                   // carried along so that later stages need no join
  std::string planner;               // configuration that made it, e.g. "ff", "astar-lmcut"
  std::string status;                // "solved", "unsolvable", "limit"
  std::vector<std::string> actions;  // ground actions "(navigate l0 l1)", a_1 .. a_N
  double cost = 0;
  SearchStatistics statistics;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("plan_id", self.plan_id);
    v("problem", self.problem);
    v("planner", self.planner);
    v("status", self.status);
    v("actions", self.actions);
    v("cost", self.cost);
    v("statistics", self.statistics);
  }
};

// The (current, next) labels of one action; each is a set of task labels, empty = the paper's ∅.
struct StepLabel {
  static constexpr std::string_view type_name = "StepLabel";
  std::vector<std::string> current;
  std::vector<std::string> next;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("current", self.current);
    v("next", self.next);
  }
};

struct LabeledPlan {
  static constexpr std::string_view type_name = "LabeledPlan";
  static constexpr std::uint32_t schema_version = 1;
  static constexpr bool made_by_users = true;
  static constexpr std::string_view action_labels = "/labels";
  static constexpr std::string_view action_names = "/plan/actions";
  Plan plan;
  std::vector<StepLabel> labels;  // entry 0 is a_0 (START); size = actions + 1
  std::string labeler;            // who labeled: "rover-oracle", "blocks-uniform-cost", "human:<file>"
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("plan", self.plan);
    v("labels", self.labels);
    v("labeler", self.labeler);
  }
};

struct Attribute {
  static constexpr std::string_view type_name = "Attribute";
  std::string name;
  double value = 1.0;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("name", self.name);
    v("value", self.value);
  }
};

struct FeatureItem {
  static constexpr std::string_view type_name = "FeatureItem";
  std::vector<Attribute> attributes;
  std::string label;  // the CRF's label for this item (empty when unlabeled)
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("attributes", self.attributes);
    v("label", self.label);
  }
};

// Version 2 (issue 31) adds `attributes`: where the sequence comes from (the plan's domain and
// task set, stages/domain_identity.hpp), which the train stage records in the model so that a
// model of another domain is refused.
struct FeatureSequence {
  static constexpr std::string_view type_name = "FeatureSequence";
  static constexpr std::uint32_t schema_version = 2;
  std::string sequence_id;
  std::string group_id;   // cross-validation folds never split a group
  std::string templates;  // feature templates that made the attributes
  std::vector<FeatureItem> items;
  std::vector<KeyValue> attributes;  // domain, domain_signature, domain_hash, tasks_hash (empty: unknown)
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("sequence_id", self.sequence_id);
    v("group_id", self.group_id);
    v("templates", self.templates);
    v("items", self.items);
    v("attributes", self.attributes);
  }
};

struct Score {
  static constexpr std::string_view type_name = "Score";
  static constexpr std::uint32_t schema_version = 1;
  static constexpr std::string_view action_labels = "/predicted";
  std::string plan_id;
  std::string group_id;
  std::string candidate_set;  // plans competing for selection share it
  std::string model;          // content hash of the model that predicted
  std::vector<StepLabel> predicted;
  double theta = kUndefined;
  double beta = kUndefined;
  double theta_true = kUndefined;  // undefined when no ground-truth labeler is configured
  double beta_true = kUndefined;
  std::uint64_t plan_length = 0;
  double plan_cost = 0;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("plan_id", self.plan_id);
    v("group_id", self.group_id);
    v("candidate_set", self.candidate_set);
    v("model", self.model);
    v("predicted", self.predicted);
    v("theta", self.theta);
    v("beta", self.beta);
    v("theta_true", self.theta_true);
    v("beta_true", self.beta_true);
    v("plan_length", self.plan_length);
    v("plan_cost", self.plan_cost);
  }
};

// Cross-validation (the cv stage, stages/cv.hpp): one record per candidate model (a feature
// template set and an L2 weight c2) with its per-fold figures; exactly one record of a cv output
// has selected = true, the candidate the stage chose, which the featurize and train steps of a
// pipeline read through their `selection` input.
struct MeanSd {
  static constexpr std::string_view type_name = "MeanSd";
  double mean = kUndefined;
  double sd = kUndefined;  // sample standard deviation over folds (0 for one fold)
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("mean", self.mean);
    v("sd", self.sd);
  }
};

struct CvFold {
  static constexpr std::string_view type_name = "CvFold";
  std::uint32_t fold = 0;
  std::uint64_t train_sequences = 0;
  std::uint64_t test_sequences = 0;
  std::uint64_t test_items = 0;
  std::vector<std::string> test_groups;  // the groups (source problems) this fold tests, sorted
  double accuracy = kUndefined;          // items whose CRF label equals the gold one (a_0 included)
  double current_accuracy = kUndefined;  // items whose current label (a set) equals the gold one
  double theta_error = kUndefined;       // mean over the fold's test plans of |θ_CRF − θ*|
  double beta_error = kUndefined;        // mean |β_CRF − β*|; undefined under the current-only scheme
  std::uint64_t iterations = 0;          // of the trainer on this fold's training part
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("fold", self.fold);
    v("train_sequences", self.train_sequences);
    v("test_sequences", self.test_sequences);
    v("test_items", self.test_items);
    v("test_groups", self.test_groups);
    v("accuracy", self.accuracy);
    v("current_accuracy", self.current_accuracy);
    v("theta_error", self.theta_error);
    v("beta_error", self.beta_error);
    v("iterations", self.iterations);
  }
};

struct CvResult {
  static constexpr std::string_view type_name = "CvResult";
  static constexpr std::uint32_t schema_version = 1;
  std::string candidate;        // "templates=ours c2=0.1": unique within one cv output
  std::string templates;        // canonical template spec of the candidate's sequences
  double c2 = 1;                // the candidate's L2 weight
  std::string label_scheme;     // "pair" or "current"
  std::uint32_t folds = 0;
  std::uint64_t seed = 0;       // of the fold assignment
  std::uint64_t sequences = 0;  // in the whole corpus
  std::uint64_t groups = 0;     // distinct group_ids (source problems) in the corpus
  std::vector<CvFold> per_fold;
  MeanSd accuracy;
  MeanSd current_accuracy;
  MeanSd theta_error;
  MeanSd beta_error;
  std::string criterion;        // what the selection compared: accuracy, theta_error or beta_error
  bool selected = false;        // the candidate chosen (one per cv output)
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("candidate", self.candidate);
    v("templates", self.templates);
    v("c2", self.c2);
    v("label_scheme", self.label_scheme);
    v("folds", self.folds);
    v("seed", self.seed);
    v("sequences", self.sequences);
    v("groups", self.groups);
    v("per_fold", self.per_fold);
    v("accuracy", self.accuracy);
    v("current_accuracy", self.current_accuracy);
    v("theta_error", self.theta_error);
    v("beta_error", self.beta_error);
    v("criterion", self.criterion);
    v("selected", self.selected);
  }
};

}  // namespace explica::formats
