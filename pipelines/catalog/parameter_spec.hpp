#pragma once
// The one parameter checker: every stage parameter, `-p`/`--set` override, pipeline TOML value
// and numeric CLI flag is declared once as a typed ParameterSpec (integer range, finite real
// range, boolean, choice, comma list of choices, text) and checked against it before any work
// starts, with one message form naming the parameter, the value and what is allowed:
//
//   stage generate, parameter 'count' = -5: must be an integer in [0, 10000000]
//   option --count = -5: must be an integer in [0, 10000000]
//
// An integer is an integer: "-5" for a count, 1.5, "abc", 1e400 are refused, not rounded or
// wrapped; reals must be finite (nan and inf are refused); booleans are true or false.  Values
// are checked, never rewritten: the stage gets what the user wrote.  What a run hashes (its run
// id and the identity stamped into its outputs) is each value in its canonical form
// (identity_value: a real 1 and 1.0 are one value, an integer "5" is 5), and only the
// parameters whose spec says they can change the output (`identity`; threads cannot).  Bounds used throughout (documented in README):
//   counts of generated items   [0, 10000000]   (kMaxCount)
//   seeds                       [0, 2^64 - 1]
//   threads                     [0, 256] where 0 = one per core, else [1, 256]
#include <CLI/CLI.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "formats/json_view.hpp"

namespace explica::pipelines {

inline constexpr std::uint64_t kMaxCount = 10'000'000;
inline constexpr std::uint64_t kMaxThreads = 256;

struct ParameterSpec {
  enum class Type { Integer, Real, Boolean, Choice, ChoiceList, Text };

  std::string name;
  Type type = Type::Text;
  std::string default_text;  // as `explica stages` shows it
  std::string help;
  // Integer: [min_integer, max_integer]; Real: [min_real, max_real], always finite.
  std::int64_t min_integer = 0;
  std::uint64_t max_integer = std::numeric_limits<std::uint64_t>::max();
  double min_real = 0;
  double max_real = std::numeric_limits<double>::max();
  bool min_excluded = false, max_excluded = false;  // Real: (min, ... / ..., max)
  // Choice: one of `choices`.  ChoiceList: one of `choices` or a comma-separated list of `items`.
  std::vector<std::string> choices;
  std::vector<std::string> items;
  // Whether the value can change the stage's output.  false for settings such as `threads`
  // (the same bytes for any count): they stay out of the run id and the header's identity, so a
  // dataset made on a 2-core laptop and on a 32-core node has one run id and one cache entry.
  bool identity = true;
  // A glob naming a set of the user's files (Text): in a pipeline, relative to the pipeline
  // file's folder, and every matched file's name and content hash join the run id, as a
  // `*_file` parameter's content does (pipelines/runner/pipeline_runner.cpp).
  bool file_glob = false;
  // A path to one of the user's files (Text; built by file_parameter): in a pipeline, relative to
  // the pipeline file's folder, and the file's content hash joins the run id (the runner); a
  // step given one runs in the coordinator's process, where the file is (sharding/shard_plan.cpp).
  bool names_file = false;

  // What the value must be, as the message ends: "an integer in [0, 10000000]".
  std::string allowed() const;
  // nullopt when `value` is allowed.
  std::optional<std::string> problem(const formats::Json& value) const;
};

// Builders, so a stage's table reads as one line per parameter.
ParameterSpec integer_parameter(std::string name, std::int64_t min, std::uint64_t max, std::string default_text,
                                std::string help);
ParameterSpec real_parameter(std::string name, double min, double max, std::string default_text, std::string help);
ParameterSpec boolean_parameter(std::string name, std::string default_text, std::string help);
ParameterSpec choice_parameter(std::string name, std::vector<std::string> choices, std::string default_text,
                               std::string help);
ParameterSpec choice_list_parameter(std::string name, std::vector<std::string> choices, std::vector<std::string> items,
                                    std::string default_text, std::string help);
ParameterSpec text_parameter(std::string name, std::string default_text, std::string help);
ParameterSpec file_glob_parameter(std::string name, std::string default_text, std::string help);
ParameterSpec file_parameter(std::string name, std::string default_text, std::string help);
// The usual ones.
ParameterSpec seed_parameter(std::string default_text = "1", std::string help = "seed: same seed, same bytes");
ParameterSpec threads_parameter(std::string default_text, std::string help, bool zero_is_auto);

// The default a stage gets when the parameter is not given: default_text read as -p reads a
// value, when the spec allows it; nullopt when default_text only describes what absence means
// ("all", "search's default").
std::optional<formats::Json> default_value(const ParameterSpec& spec);

// The value as run ids hash it: reals as JSON reals (1 -> 1.0), integers, booleans and reals
// given as text parsed; anything else unchanged.  Only for values that passed problem().
formats::Json identity_value(const ParameterSpec& spec, const formats::Json& value);

// A value as messages show it: plain when short printable text, else JSON-escaped and cut to 80.
std::string shown_value(const formats::Json& value);

// Throws cli::InputError "stage S, parameter 'K' = V: must be ..." for the first key that is
// not declared or whose value is not allowed.
void check_parameters(const std::string& stage, const std::vector<ParameterSpec>& specs,
                      const formats::Json& values);
const ParameterSpec* find_parameter(const std::vector<ParameterSpec>& specs, const std::string& name);

// The name flag_check() gives its validators: a test walks every subcommand's options and
// requires it on each numeric one (tests/pipelines/numeric_flags_test.cpp), so a new numeric
// flag checked by CLI::Range (which lets nan through) or not at all fails the suite.
inline constexpr const char* kFlagCheckName = "explica-parameter-check";

// For CLI flags: a CLI11 validator that runs the same check on the flag's text while the
// command line is parsed (before any work) and throws cli::InputError "option --count = -5:
// must be ...".  The text is read as JSON when it parses, as a string otherwise, like `-p`.
CLI::Validator flag_check(const ParameterSpec& spec, const std::string& flag);

// "KEY=VALUE" of -p/--set: VALUE as a JSON scalar when it is one, else the text.
formats::Json parameter_value_from_text(const std::string& text);

}  // namespace explica::pipelines
