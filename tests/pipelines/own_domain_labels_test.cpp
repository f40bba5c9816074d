// A domain explica has no rules for, end to end through `explica stage` as a user would run it:
// Problem records made from IPC gripper and elevators files (as an import would), candidate
// plans, the causal panel's labels, featurize, train, score and select; and `explica labels
// import` refusing a task outside the domain's set with file:line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/json_view.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;

std::string read(const std::string& relative) {
  std::ifstream in(std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/" + relative);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Problems of gripper and elevators, the public goal a part of the robot's, the domain's tasks
// file attached as the "tasks" attribute.
void write_problems(const fs::path& path) {
  struct Source {
    std::string dir, file;
    std::vector<std::string> public_goal;
  };
  const std::vector<Source> sources = {
      {"gripper", "prob01.pddl", {"(at ball1 roomb)", "(at ball2 roomb)"}},
      {"gripper", "prob02.pddl", {"(at ball1 roomb)", "(at ball3 roomb)", "(at ball5 roomb)"}},
      {"elevators-opt08-strips", "p01.pddl", {"(passenger-at p0 n4)", "(passenger-at p1 n6)"}},
      {"elevators-opt08-strips", "p02.pddl", {"(passenger-at p0 n8)", "(passenger-at p2 n0)"}},
  };
  formats::RecordFileSink<formats::Problem> sink(path.string(), R"({"test":"own-domain"})");
  for (const auto& s : sources) {
    formats::Problem p;
    p.problem_id = s.dir.substr(0, s.dir.find('-')) + "-" + s.file.substr(0, s.file.find('.'));
    p.group_id = p.problem_id;
    p.domain_name = s.dir;
    p.domain_pddl = read(s.dir + "/domain.pddl");
    p.problem_pddl = read(s.dir + "/" + s.file);
    p.public_goal = s.public_goal;
    p.attributes.push_back({"tasks", read(s.dir + "/domain.tasks")});
    sink.put(p);
  }
  sink.close();
}

std::vector<formats::Json> json_lines(const std::string& text) {
  std::vector<formats::Json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '{') out.push_back(formats::Json::parse(line));
  return out;
}

TEST(OwnDomain, CausalPanelLabelsTrainAndScoreGripperAndElevators) {
  test::ScratchDirectory scratch("explica-own-domain");
  const fs::path d = scratch.path();
  write_problems(d / "problems.rec");
  const auto stage = [&](const std::string& arguments) {
    const auto r = test::run_explica("stage " + arguments);
    EXPECT_EQ(r.exit_code, 0) << arguments << "\n" << r.output;
    return r.output;
  };
  const std::string p = d.string() + "/";
  stage("candidates --in problems=" + p + "problems.rec -o " + p + "plans.rec -p count=3 -p seed=5");
  const std::string panel = stage("label --in plans=" + p + "plans.rec -o " + p + "labeled.rec -p labeler=panel -p 'noise=\"0.15\"'");
  EXPECT_NE(panel.find("panel agreement"), std::string::npos) << panel;
  EXPECT_EQ(panel.find("disagree on 0.0 %"), std::string::npos) << "noise > 0 must make annotators disagree\n" << panel;
  stage("featurize --in plans=" + p + "labeled.rec -o " + p + "features.rec -p templates=action,action_args,state,lifted");
  stage("train --in sequences=" + p + "features.rec -o " + p + "model.rec");
  stage("label --in plans=" + p + "plans.rec -o " + p + "truth.rec -p labeler=panel -p 'noise=\"0.15\"' -p sequences=majority");
  stage("score --in plans=" + p + "truth.rec --in model=" + p + "model.rec -o " + p + "scores.rec");
  stage("select --in scores=" + p + "scores.rec -o " + p + "selected.rec");

  const auto plans = json_lines(test::shell_stdout(std::string(EXPLICA_BINARY) + " records cat " + p + "plans.rec"));
  const auto scores = json_lines(test::shell_stdout(std::string(EXPLICA_BINARY) + " records cat " + p + "scores.rec"));
  ASSERT_GE(plans.size(), 8u);  // at least two distinct candidates for each of the four problems
  ASSERT_EQ(scores.size(), plans.size());
  for (const auto& s : scores) {
    EXPECT_TRUE(s["theta"].is_number()) << s.dump();
    EXPECT_TRUE(s["theta_true"].is_number()) << s.dump();  // the panel's mean
    EXPECT_FALSE(s["candidate_set"].get<std::string>().empty());
  }
  const auto selected = json_lines(test::shell_stdout(std::string(EXPLICA_BINARY) + " records cat " + p + "selected.rec"));
  EXPECT_GE(selected.size(), 4u * 3u);  // expd, oracle, rand per problem at least
}

TEST(OwnDomain, LabelsImportRefusesATaskOutsideTheDomainsSetWithFileAndLine) {
  test::ScratchDirectory scratch("explica-own-domain");
  const fs::path d = scratch.path();
  write_problems(d / "problems.rec");
  const std::string p = d.string() + "/";
  ASSERT_EQ(test::run_explica("stage candidates --in problems=" + p + "problems.rec -o " + p + "plans.rec -p count=1").exit_code, 0);
  ASSERT_EQ(test::run_explica("stage label --in plans=" + p + "plans.rec -o " + p + "causal.rec -p labeler=causal").exit_code, 0);
  // The causal labels exported and imported again: every task is the domain's.
  ASSERT_EQ(test::run_explica("labels export " + p + "causal.rec -o " + p + "good.jsonl").exit_code, 0);
  const auto good = test::run_explica("labels import " + p + "plans.rec " + p + "good.jsonl -o " + p + "imported.rec");
  EXPECT_EQ(good.exit_code, 0) << good.output;

  // The second line names FLY, a task neither domain has.
  std::ifstream in(p + "good.jsonl");
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  const auto at = second.find("\"current\":[\"DELIVER");
  const auto at2 = at == std::string::npos ? second.find("\"current\":[\"SERVE") : at;
  ASSERT_NE(at2, std::string::npos) << second;
  const auto name_start = at2 + std::string("\"current\":[\"").size();
  second.replace(name_start, second.find('"', name_start) - name_start, "FLY");
  {
    std::ofstream out(p + "bad.jsonl");
    out << first << "\n" << second << "\n";
  }
  const auto bad = test::run_explica("labels import " + p + "plans.rec " + p + "bad.jsonl -o " + p + "bad.rec");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.jsonl:2:"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("'FLY'"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(p + "bad.rec"));

  // With --tasks the file's set is the one checked: gripper's tasks do not include SERVE-P0.
  const auto gripper_only = test::run_explica("labels import " + p + "plans.rec " + p + "good.jsonl --tasks " +
                                              EXPLICA_SOURCE_DIR + "/datasets/ipc/gripper/domain.tasks -o " + p + "g.rec");
  EXPECT_EQ(gripper_only.exit_code, 2) << gripper_only.output;
  EXPECT_NE(gripper_only.output.find("good.jsonl:"), std::string::npos) << gripper_only.output;
}

}  // namespace
}  // namespace explica
