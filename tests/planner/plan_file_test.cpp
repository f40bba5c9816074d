// IPC plan files: what other planners write must read back as the same steps.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "planner/plan_file.hpp"

namespace explica::planner {
namespace {

TEST(PlanFile, ReadsSasPlanNumberedLinesCommentsAndUpperCase) {
  const char* text =
      "; produced by some planner\n"
      "\n"
      "(PICK-UP  B)\n"
      "0: (STACK B A) [1]\n"
      "1.000: (unstack b a) [1.000]  ; a comment\n"
      "; cost = 3 (unit cost)\n";
  EXPECT_EQ(parse_plan_text(text), (std::vector<std::string>{"(pick-up b)", "(stack b a)", "(unstack b a)"}));
}

TEST(PlanFile, WritesFastDownwardFormatThatReadsBack) {
  std::vector<std::string> steps{"(a x)", "(b x y)"};
  std::string text = format_plan_text(steps, 7, false);
  EXPECT_EQ(text, "(a x)\n(b x y)\n; cost = 7 (general cost)\n");
  EXPECT_EQ(parse_plan_text(text), steps);
  EXPECT_EQ(format_plan_text({}, 0, true), "; cost = 0 (unit cost)\n");
}

TEST(PlanFile, RejectsGarbageWithLineNumber) {
  try {
    parse_plan_text("(a)\nnot a step\n", "x.plan");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("x.plan:2:"));
  }
}

}  // namespace
}  // namespace explica::planner
