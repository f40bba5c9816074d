#pragma once
// Every environment variable explica reads, declared once with a ParameterSpec (issue 33), and
// checked with the flag rules before any command does its work: `SLURM_ARRAY_TASK_ID=abc
// explica slurm-task spec.json` exits 2 with
//
//   environment variable SLURM_ARRAY_TASK_ID = abc: must be an integer in [0, 1099511627776]
//
// instead of reading "abc" as shard 0.  An empty value is no value (as an unset one).  Commands
// check the whole table when they start (command_registry.hpp's on_run), so the readers below
// the catalog (pipelines/dds/, endpoints/, versioning/, which may not include it) read values
// already checked; readers above it take them through environment_text / environment_integer.
// A test requires every getenv(...) of the tree to name a variable of this table
// (tests/pipelines/parameter_checks_test.cpp), so a new one cannot skip the check.
// CYCLONEDDS_URI is Cyclone DDS's: explica only asks whether it is set (it may hold an XML
// document, which no printable-text rule fits), so its value is not checked.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pipelines/catalog/parameter_spec.hpp"

namespace explica::pipelines {

struct EnvironmentVariable {
  ParameterSpec spec;          // spec.name is the variable's name
  bool presence_only = false;  // only whether it is set is read (CYCLONEDDS_URI)
};

const std::vector<EnvironmentVariable>& environment_variables();

// Throws cli::InputError "environment variable NAME = VALUE: must be ..." for the first set
// variable of the table whose value its spec refuses.
void check_environment();

// The checked value; nullopt when unset or empty.  Throws std::logic_error for a name not in the
// table, cli::InputError for a refused value.
std::optional<std::string> environment_text(const std::string& name);
std::optional<std::uint64_t> environment_integer(const std::string& name);

}  // namespace explica::pipelines
