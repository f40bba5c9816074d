#pragma once
// What a step's Slurm jobs ask for (run --slurm, pipelines/slurm/): ONE table of keys, read by
// every consumer — the pipeline loader's check of [steps.slurm] (pipelines/runner/
// pipeline_definition.cpp, file:line on a bad key or value), the `explica run --slurm-KEY` flags
// and their --help (pipelines/commands/run_commands.cpp), and the sbatch command line the Slurm
// executor builds for each attempt (pipelines/slurm/).  Adding a resource is one line of the
// table in the .cpp.  It sits in runner/ because it is part of what a pipeline file may say;
// slurm/ (above) reads it.
//
//   key               [steps.slurm] value                 --slurm-KEY flag         sbatch
//   partition, account, qos, constraint, gres, gpus
//                     "text"                               --slurm-qos TEXT         --qos=TEXT (as written)
//   time              "30" or ["30", "2:00:00"]            --slurm-time 30,2:00:00  --time per attempt
//   mem               "2G" or ["2G", "8G"]                 --slurm-mem 2G,8G        --mem per attempt
//   cpus              1..4096                              --slurm-cpus N           --cpus-per-task=N
//   mem_retry_factor  1..100 (default 1)                   --slurm-mem-retry-factor each retry past the list: mem x F
//   time_retry_factor 1..100 (default 1)                   --slurm-time-retry-factor
//   extra             "--exclusive" or ["--exclusive", "--mail-type=END,FAIL"]
//                                                          --slurm-extra ARG (repeatable): one sbatch argument each
//
// Per attempt (Snakemake's `attempt` in resources): attempt a (1, 2, ...) of a task asks for the
// list's a-th value, the last one repeating, times FACTOR^(a - length of the list).  Decision:
// every retry raises, whatever the failure was (as Snakemake's attempt does), so what a retry asks
// for never depends on how Slurm worded the previous failure.  Without mem the executor computes
// a default (pipelines/slurm/slurm_step.hpp); without time the cluster's default applies and
// time_retry_factor has nothing to scale.  Values are passed to sbatch without a shell, one
// argument each; mem and time are checked in Slurm's own formats (mem: an integer with K, M, G or T,
// default M; time: minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS, or UNLIMITED), extra
// arguments must start with '-' and must not be one the executor sets itself (--array, --output,
// --error, --wrap, --parsable, --chdir, --job-name).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "formats/json_view.hpp"

namespace explica::pipelines {

struct ParameterSpec;  // catalog/parameter_spec.hpp

struct SlurmResourceKey {
  enum class Form { Text, PerAttempt, Count, Factor, Arguments };
  std::string key;     // in [steps.slurm]; the flag is --slurm-KEY with '_' written '-'
  Form form = Form::Text;
  std::string sbatch;  // Text: sbatch's option (--qos); empty for the keys the executor reads itself
  std::string help;    // the flag's --help
  std::string flag() const;
};

// The table (in the .cpp), in the order --help lists the flags.
const std::vector<SlurmResourceKey>& slurm_resource_keys();
const SlurmResourceKey* find_slurm_resource_key(const std::string& key);

// The checker's spec of a Count or Factor key (for its flag's flag_check); nullptr for the others.
const ParameterSpec* slurm_resource_number_spec(const SlurmResourceKey& key);

// What is wrong with `value` for `key` ("must be ..."); nullopt when it is allowed.
std::optional<std::string> slurm_resource_problem(const SlurmResourceKey& key, const nlohmann::json& value);

// A flag's text as a [steps.slurm] value: PerAttempt split at commas, Count and Factor as numbers.
nlohmann::json slurm_resource_value_from_text(const SlurmResourceKey& key, const std::string& text);

// A run's or a step's resources: key -> checked value.
struct SlurmResources {
  nlohmann::json values = nlohmann::json::object();

  // The run's, overridden key by key by a step's [steps.slurm] table (checked when loaded).
  SlurmResources overridden_by(const nlohmann::json& step_table) const;
  bool has(const std::string& key) const { return values.contains(key); }
  std::string text(const std::string& key) const;  // empty when not given
  unsigned count(const std::string& key) const;    // 0 when not given
  std::vector<std::string> arguments() const;      // extra
  // mem (in MB, as --mem=NM) and time of attempt `attempt` (1-based); nullopt: not given.
  // A list's own values are passed as written; scaled ones are printed by the executor.
  std::optional<std::string> mem_for_attempt(unsigned attempt, std::optional<std::uint64_t> default_mb) const;
  std::optional<std::string> time_for_attempt(unsigned attempt) const;
};

// Slurm's formats, for the checks above and for scaling.  nullopt when the text is not one.
std::optional<std::uint64_t> slurm_memory_mb(const std::string& text);  // "2G" -> 2048, "500" -> 500, "1K" -> 1
inline constexpr std::uint64_t kSlurmUnlimitedTime = ~std::uint64_t{0};
std::optional<std::uint64_t> slurm_time_seconds(const std::string& text);  // "30" -> 1800; UNLIMITED -> kSlurmUnlimitedTime
std::string slurm_time_text(std::uint64_t seconds);                        // 5400 -> "1:30:00", days as D-HH:MM:SS

}  // namespace explica::pipelines
