// Which steps are cut into shards (see shard_plan.hpp for the decisions and why).
#include "pipelines/sharding/shard_plan.hpp"

#include <algorithm>
#include <stdexcept>

#include "formats/record_file_reader.hpp"
#include "pipelines/catalog/stage_parameters.hpp"

namespace explica::sharding {

ShardPlan plan_step(const pipelines::StageKind& kind, const pipelines::StageRun& run) {
  // A parameter naming one of the user's files (ParameterSpec::names_file: labels_file,
  // manifest_file, ...) or a glob of them (file_glob: import_problems, import_plans) names files
  // only this host has.
  for (const auto& spec : kind.parameters)
    if ((spec.names_file || spec.file_glob) && run.parameters.values().contains(spec.name))
      return {StepPlacement::Coordinator, ""};
  using Kind = pipelines::StageSharding::Kind;
  switch (kind.sharding.kind) {
    case Kind::InputRecords: return {StepPlacement::RecordWise, kind.sharding.role};
    case Kind::GeneratedCount: return {StepPlacement::RecordWise, ""};
    case Kind::Whole: return {StepPlacement::WholeInput, ""};
    case Kind::Undeclared: break;
  }
  throw std::logic_error(*pipelines::stage_kind_defect(kind));  // the catalog refuses such a kind
}

std::vector<ShardRange> cut_step(const pipelines::StageKind& kind, const pipelines::StageRun& run, const ShardPlan& plan,
                                 std::uint64_t shard_size) {
  const nlohmann::json& parameters = run.parameters.values();
  if (plan.placement != StepPlacement::RecordWise) return {ShardRange{parameters, 0, 0}};
  const std::uint64_t R = std::max<std::uint64_t>(1, shard_size);
  std::vector<ShardRange> out;
  if (plan.sharded_role.empty()) {  // generate: shards of problems by index
    // Read as the generate adapter reads them (same defaults, numbers given as text accepted).
    pipelines::StageParameters read(kind.name, parameters);
    const std::uint64_t count = read.get<std::uint64_t>("count");
    const std::uint64_t first = read.get<std::uint64_t>("first_index");
    for (std::uint64_t k = 0; k == 0 || k * R < count; ++k) {
      nlohmann::json p = parameters;
      p["count"] = std::min(R, count - std::min(count, k * R));
      p["first_index"] = first + k * R;
      out.push_back({std::move(p), 0, 0});
    }
    return out;
  }
  const std::uint64_t records =
      formats::RecordFileReader::read_header_and_footer(run.input(plan.sharded_role).location).second.record_count;
  for (std::uint64_t k = 0; k == 0 || k * R < records; ++k)
    out.push_back({parameters, k * R, std::min(R, records - std::min(records, k * R))});
  return out;
}

}  // namespace explica::sharding
