#pragma once
// IPC plan files as VAL and Fast Downward's sas_plan use them:
//   (navigate rover0 waypoint0 waypoint1)
//   ...
//   ; cost = 12 (unit cost)
// Reading tolerates blank lines, ';' comments, upper case, and numbered lines from other planners
// ("0: (a b) [1]", "0.000: (a b) [1.000]").  Anything else is an error "file:line:column: what":
// a missing ')' or ']', a nested '(', an empty step '()', text after a step, a control byte (NUL),
// a line longer than kMaxPlanLineBytes.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace explica::planner {

inline constexpr std::size_t kMaxPlanLineBytes = 65536;

// Normalized steps "(a b c)", lower case.  Throws std::runtime_error "file:line:column: ..." on a
// line that is neither steps nor a comment.
std::vector<std::string> parse_plan_text(std::string_view text, const std::string& file = "plan");
// The same read, keeping where each step stands and the cost the file claims (`import plans`
// names the line of a failing step).  `cost` is the N of a comment "; cost = N" (N an integer,
// "12" or "12.0"; the first such comment counts; other comments are ignored).
struct LocatedPlan {
  std::vector<std::string> steps;
  std::vector<std::size_t> step_lines;  // 1-based line of each step
  std::optional<std::int64_t> cost;
  std::size_t cost_line = 0;
  std::size_t lines = 0;                // lines in the text
};
LocatedPlan parse_located_plan_text(std::string_view text, const std::string& file = "plan");

// Throws formats::TextFileError (formats/text_file.hpp) "FILE: is a folder" / "FILE: cannot read: REASON", then as above.
std::vector<std::string> read_plan_file(const std::string& path);

// The sas_plan text: one step per line and the cost comment.
std::string format_plan_text(const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost);
void write_plan_file(const std::string& path, const std::vector<std::string>& steps, std::int64_t cost, bool unit_cost);

}  // namespace explica::planner
