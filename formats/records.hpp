#pragma once
// The typed records that stages exchange.  Each top-level type has a schema version; change a
// type's fields and you must bump its version (the schema hash changes either way, and readers
// refuse a file whose hash they do not know).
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

struct FeatureSequence {
  static constexpr std::string_view type_name = "FeatureSequence";
  static constexpr std::uint32_t schema_version = 1;
  std::string sequence_id;
  std::string group_id;   // cross-validation folds never split a group
  std::string templates;  // feature templates that made the attributes
  std::vector<FeatureItem> items;
  template <class Self, class V>
  static void fields(Self& self, V& v) {
    v("sequence_id", self.sequence_id);
    v("group_id", self.group_id);
    v("templates", self.templates);
    v("items", self.items);
  }
};

struct Score {
  static constexpr std::string_view type_name = "Score";
  static constexpr std::uint32_t schema_version = 1;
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

}  // namespace explica::formats
