#pragma once
// Problem records made from the IPC files of datasets/ipc, as an import would make them, for the
// stage tests that plan, label or make candidates on domains explica has no rules for.
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "formats/records.hpp"

namespace explica::stages::testing {

// The text of datasets/ipc/RELATIVE.
inline std::string read_ipc(const std::string& relative) {
  std::ifstream in(std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/" + relative);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// datasets/ipc/DIR/FILE with DIR/domain.pddl; problem_id (and group_id) "DIR-FILE".
inline formats::Problem ipc_problem(const std::string& dir, const std::string& file,
                                    std::vector<std::string> public_goal = {}) {
  formats::Problem p;
  p.problem_id = dir + "-" + file;
  p.group_id = p.problem_id;
  p.domain_name = dir;
  p.domain_pddl = read_ipc(dir + "/domain.pddl");
  p.problem_pddl = read_ipc(dir + "/" + file);
  p.public_goal = std::move(public_goal);
  return p;
}

}  // namespace explica::stages::testing
