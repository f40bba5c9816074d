// The consumer-list test of trainers (issue 34): every algorithm of crf::training_algorithms()
// is a choice of the train stage's `algorithm` parameter (and so of `explica train -p`, `explica
// stages` and Python), each of its own parameters is in the crf layer's range table and the
// train stage's parameter table, and `explica train -p algorithm=NAME` trains with it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "crf/training_algorithm.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "tests/child_process.hpp"
#include "tests/scratch_directory.hpp"

namespace explica {
namespace {

TEST(TrainerRegistry, EveryAlgorithmReachesEveryConsumer) {
  const auto specs = pipelines::trainer_parameters();
  const pipelines::ParameterSpec* algorithm = pipelines::find_parameter(specs, "algorithm");
  ASSERT_NE(algorithm, nullptr);
  for (const auto* a : crf::training_algorithms()) {
    EXPECT_FALSE(algorithm->problem(formats::Json(a->name()))) << a->name() << " is not a train stage choice";
    for (const auto& alias : a->aliases()) EXPECT_FALSE(algorithm->problem(formats::Json(alias))) << alias;
    EXPECT_EQ(crf::find_training_algorithm(a->name()), a);
    for (const auto& p : a->parameters()) {
      if (!p.own) continue;
      EXPECT_NE(crf::find_trainer_option_range(p.name), nullptr) << a->name() << ": " << p.name;
      EXPECT_NE(pipelines::find_parameter(specs, p.name), nullptr) << a->name() << ": " << p.name;
    }
  }
}

TEST(TrainerRegistry, ExplicaTrainRunsEveryAlgorithm) {
  test::ScratchDirectory dir("trainer_registry");
  const auto data = dir.path() / "train.txt";
  {
    std::ofstream out(data);
    for (int s = 0; s < 20; ++s) out << "B\tw=the\tpos=DT\nI\tw=cat\tpos=NN\nO\tw=sat\tpos=VB\n\n";
  }
  for (const auto* a : crf::training_algorithms()) {
    const auto model = dir.path() / (std::string(a->name()) + ".rec");
    test::ChildProcess train({EXPLICA_BINARY, "train", "--format", "crfsuite", data.string(), "-o", model.string(),
                              "-p", std::string("algorithm=") + a->name(), "-p", "max_iterations=5"},
                             dir.path() / a->name());
    EXPECT_EQ(train.wait(std::chrono::seconds(60)), 0) << a->name() << ": " << train.errors();
    EXPECT_TRUE(std::filesystem::exists(model)) << a->name();
  }
}

}  // namespace
}  // namespace explica
