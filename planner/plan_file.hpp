#pragma once
// IPC plan files as VAL and Fast Downward's sas_plan use them:
//   (navigate rover0 waypoint0 waypoint1)
//   ...
//   ; cost = 12 (unit cost)
// Reading tolerates blank lines, ';' comments, upper case, and numbered lines from other planners
// ("0: (a b) [1]", "0.000: (a b) [1.000]").
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace explica::planner {

// Normalized steps "(a b c)", lower case.  Throws std::runtime_error "file:line: ..." on a
// line that is neither a step nor a comment.
std::vector<std::string> parse_plan_text(std::string_view text, const std::string& file = "plan");
std::vector<std::string> read_plan_file(const std::string& path);

// The sas_plan text: one step per line and the cost comment.
std::string format_plan_text(const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost);
void write_plan_file(const std::string& path, const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost);

}  // namespace explica::planner
