#pragma once
// The stage kinds the runner knows: name, version (bump it when a stage's output for the same
// input changes, so datasets made by the old one count as stale), typed inputs and output, and
// an adapter that reads parameters, opens endpoints and calls the pure stage function.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "formats/json_view.hpp"
#include "pipelines/endpoints/endpoint.hpp"
#include "pipelines/catalog/stage_parameters.hpp"

namespace explica::pipelines {

struct StageRun {
  std::map<std::string, Endpoint> inputs;  // role -> endpoint
  Endpoint output;
  StageParameters parameters;
  std::string header_parameters;  // canonical JSON stamped into the output's header
  const Endpoint& input(const std::string& role) const;
};

struct StageInputRole {
  std::string role;
  std::string record_type;
  bool optional = false;
};

// How `run --distributed` and `run --slurm` may cut a step of a kind into shards
// (pipelines/sharding/shard_plan.hpp applies it).  Every kind declares one; the catalog refuses a
// kind that does not (std::logic_error), so a new stage never runs whole by accident.
struct StageSharding {
  enum class Kind { Undeclared, Whole, InputRecords, GeneratedCount };
  Kind kind = Kind::Undeclared;
  std::string role;  // InputRecords: the input role whose records are cut
  // One shard, every input whole: the output depends on records together (train, select, cv).
  static StageSharding whole() { return {Kind::Whole, ""}; }
  // Record-wise: each output record depends on one record of `role` (and on whole side inputs
  // such as a model), every seed derived from the record itself, never from its position, so
  // the output is the shards' outputs concatenated in input order.
  static StageSharding input_records(std::string role) { return {Kind::InputRecords, std::move(role)}; }
  // Record-wise without an input: shards of the `count` records from `first_index` (generate).
  static StageSharding generated_count() { return {Kind::GeneratedCount, ""}; }
};

struct StageKind {
  std::string name;
  int version = 1;
  std::string summary;
  std::vector<StageInputRole> inputs;
  std::string output_type;
  std::vector<ParameterSpec> parameters;  // every parameter, checked before the stage runs
  StageSharding sharding;                  // required (see StageSharding)
  std::string parameters_help;             // notes beyond the parameter list (optional)
  // Checks between parameters (a range's min <= max, ...), optional; throws cli::InputError.
  std::function<void(const formats::Json& parameters)> check_combination;
  std::function<void(StageRun&)> run;
};

// The catalog of stage kinds.  It is defined in stage_adapters/stage_adapters.cpp, the room that
// knows every built-in kind (filled with them on first use); catalog/ only declares it.
// Throws std::logic_error for a kind that does not declare its sharding, or cuts a role it lacks.
void add_stage_kind(StageKind kind);
const StageKind* find_stage_kind(const std::string& name);
std::vector<const StageKind*> stage_kinds();

// The std::logic_error add_stage_kind throws for `kind`'s declarations, or nullopt when they are whole.
std::optional<std::string> stage_kind_defect(const StageKind& kind);

// Every check of a stage's parameters that needs no input: each value against its spec, then
// the stage's combination check.  Pipeline loading and --set run it, before any work.
void check_stage_parameters(const StageKind& kind, const formats::Json& parameters);

// A stage kind's declared parameter, for the CLI flags that set the same thing (explica generate
// --count checks what generate's `count` does).  A missing one is a programming error.
const ParameterSpec& stage_parameter(const std::string& kind, const std::string& name);

}  // namespace explica::pipelines
