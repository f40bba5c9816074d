#pragma once
// Shared helpers of the planner tests: benchmark paths and loading.
#include <cstdlib>
#include <string>

#include "planner/task.hpp"

namespace explica::planner::testing {

inline std::string ipc(const std::string& relative) { return std::string(EXPLICA_SHARED_DIR) + "/benchmarks/ipc/" + relative; }

inline Task load_ipc(const std::string& domain_dir, const std::string& problem_file) {
  return load_task_files(ipc(domain_dir + "/domain.pddl"), ipc(domain_dir + "/" + problem_file));
}

inline bool sanitize_build() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

}  // namespace explica::planner::testing
