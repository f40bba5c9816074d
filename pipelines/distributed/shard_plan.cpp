// Which steps are cut into shards (see shard_plan.hpp for the decisions and why).
#include "pipelines/distributed/shard_plan.hpp"

#include <map>

namespace explica::distributed {

ShardPlan plan_step(const pipelines::StageKind& kind, const pipelines::StageRun& run) {
  for (const auto& [key, value] : run.parameters.values().items())
    if (key.size() > 5 && key.compare(key.size() - 5, 5, "_file") == 0) return {StepPlacement::Coordinator, ""};
  static const std::map<std::string, std::string> record_wise = {
      {"generate", ""},        {"solve", "problems"}, {"candidates", "problems"}, {"label", "plans"},          {"permute", "plans"},
      {"featurize", "plans"},  {"score", "plans"},    {"synthesize", "problems"},
  };
  const auto it = record_wise.find(kind.name);
  if (it == record_wise.end()) return {StepPlacement::WholeInput, ""};
  return {StepPlacement::RecordWise, it->second};
}

}  // namespace explica::distributed
