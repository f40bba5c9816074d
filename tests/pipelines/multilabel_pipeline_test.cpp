// pipelines/multilabel.toml end to end at a small scale: set labels occur in the truth, the cv
// step's choice reaches featurize and train through their `selection` input, the report shows
// both; and a step that is given c2 twice (parameter and selection) is refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "crf/model_file.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "stages/train.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;

bool sanitized() { return std::getenv("EXPLICA_SANITIZE_BUILD") != nullptr; }

TEST(MultiLabelPipeline, SetLabelsEndToEndWithTheModelChosenByCrossValidation) {
  if (sanitized()) GTEST_SKIP() << "Release only (slow under the sanitizers)";
  const fs::path out = fs::temp_directory_path() / ("explica-multilabel-" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string args = std::string(EXPLICA_SOURCE_DIR) + "/pipelines/multilabel.toml --out " + out.string() +
                           " --set train_problems.count=40 --set test_problems.count=10 --set cv.c2_grid=0.1,10";
  const auto run = test::run_explica("run " + args);
  ASSERT_EQ(run.exit_code, 0) << run.output;

  // Exactly one candidate selected; the model was trained with its c2 and its templates.
  std::vector<formats::CvResult> results;
  formats::RecordFileSource<formats::CvResult> cv(out / "cv.rec");
  for (formats::CvResult r; cv.next(r);) results.push_back(r);
  ASSERT_EQ(results.size(), 4u);  // paper|ours x 0.1,10
  const formats::CvResult* chosen = nullptr;
  for (const auto& r : results)
    if (r.selected) chosen = chosen ? nullptr : &r;
  ASSERT_NE(chosen, nullptr) << "not exactly one selected candidate";
  std::vector<formats::KeyValue> training;
  crf::load_model(out / "model.rec", &training);
  EXPECT_EQ(std::stod(stages::provenance_value(training, "c2", "")), chosen->c2);
  EXPECT_EQ(stages::provenance_value(training, "templates", ""), chosen->templates);
  formats::RecordFileSource<formats::FeatureSequence> features(out / "train_features.rec");
  formats::FeatureSequence first;
  ASSERT_TRUE(features.next(first));
  EXPECT_EQ(first.templates, chosen->templates);

  // The truth has set labels, and the CRF's labels are sets where it learned them.
  bool set_label = false;
  formats::RecordFileSource<formats::LabeledPlan> labeled(out / "train_labeled.rec");
  for (formats::LabeledPlan p; labeled.next(p);)
    for (const auto& step : p.labels) set_label = set_label || step.current.size() > 1;
  EXPECT_TRUE(set_label);
  const std::string page = slurp(out / "report.md");
  EXPECT_NE(page.find("How often an action serves several tasks"), std::string::npos) << page;
  EXPECT_NE(page.find("CV chose **c2 = "), std::string::npos) << page;
  EXPECT_NE(page.find("β by eq7-sets"), std::string::npos) << page;
  const std::string sets_csv = slurp(out / "report" / "label-sets.csv");
  EXPECT_EQ(sets_csv.rfind("input,kind,plans,actions,empty,one_task,set,next_set,most_frequent_set\n", 0), 0u) << sets_csv;

  // c2 twice: a parameter beside the selection is an error (exit 2) naming both.
  const auto twice = test::run_explica("stage train --in sequences=" + (out / "train_features.rec").string() +
                                       " --in selection=" + (out / "cv.rec").string() + " -o " +
                                       (out / "twice.rec").string() + " -p c2=2");
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_NE(twice.output.find("c2 is given twice"), std::string::npos) << twice.output;
  // A selection that is not a cv output (no selected record) is refused.
  const auto not_cv = test::run_explica("stage featurize --in plans=" + (out / "test_labeled.rec").string() +
                                        " --in selection=" + (out / "scores.rec").string() + " -o " +
                                        (out / "x.rec").string());
  EXPECT_EQ(not_cv.exit_code, 2) << not_cv.output;
  fs::remove_all(out);
}

}  // namespace
}  // namespace explica
