#pragma once
// Helpers of the planner tests: paths of the IPC tasks committed in datasets/ipc/, and loading.
#include <cstdlib>
#include <string>

#include "planner/task.hpp"

namespace explica::planner::testing {

inline std::string ipc(const std::string& relative) { return std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/" + relative; }

inline Task load_ipc(const std::string& domain_dir, const std::string& problem_file) {
  return load_task_files(ipc(domain_dir + "/domain.pddl"), ipc(domain_dir + "/" + problem_file));
}

inline bool sanitize_build() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

}  // namespace explica::planner::testing
