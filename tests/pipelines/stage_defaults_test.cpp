// One table each (issue 24, item 7): a stage parameter's default stands only in its spec's
// default_text (the adapters read it through StageParameters::get, which has no fallback
// argument any more), and the trainer's option ranges only in the crf layer's table, which the
// pipelines' trainer parameters are built from.  Before, `explica stages` could say one default
// while the adapter used another, and `-p num_memories=500` was refused by the pipeline (1..100)
// that the trainer itself accepts (1..1024).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "crf/trainer.hpp"
#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica {
namespace {

namespace fs = std::filesystem;
using pipelines::ParameterSpec;

// Parameters whose default_text says what absence means instead of being a value; the adapter
// reads them with optional().  A new one must be listed here, with its adapter's reading.
const std::set<std::string> kDescribedDefaults = {"generate.split", "solve.heuristic", "synthesize.heuristic"};

TEST(StageDefaults, EveryDefaultIsTheSpecsDefaultTextReadAsTheStageReadsIt) {
  std::size_t checked = 0;
  for (const pipelines::StageKind* kind : pipelines::stage_kinds()) {
    for (const ParameterSpec& spec : kind->parameters) {
      const std::string id = kind->name + "." + spec.name;
      const auto value = pipelines::default_value(spec);
      if (kDescribedDefaults.count(id)) {
        EXPECT_FALSE(value) << id << ": its default '" << spec.default_text << "' became a value; drop it from the list";
        pipelines::StageParameters p(kind->name, formats::Json::object());
        EXPECT_THROW(p.get<std::string>(spec.name), std::logic_error) << id;
        EXPECT_FALSE(p.optional<std::string>(spec.name)) << id;
        continue;
      }
      ASSERT_TRUE(value) << id << ": default_text '" << spec.default_text << "' is not a value its own check accepts ("
                         << spec.allowed() << ")";
      pipelines::StageParameters p(kind->name, formats::Json::object());
      switch (spec.type) {
        case ParameterSpec::Type::Integer:
          EXPECT_EQ(p.get<std::uint64_t>(spec.name), std::stoull(spec.default_text)) << id;
          break;
        case ParameterSpec::Type::Real:
          EXPECT_EQ(p.get<double>(spec.name), std::stod(spec.default_text)) << id;
          break;
        case ParameterSpec::Type::Boolean:
          EXPECT_EQ(p.get<bool>(spec.name), spec.default_text == "true") << id;
          break;
        default:
          EXPECT_EQ(p.get<std::string>(spec.name), spec.default_text) << id;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 60u);
}

TEST(StageDefaults, ReadingAnUndeclaredParameterIsAProgrammingError) {
  pipelines::StageParameters p("generate", formats::Json::object());
  EXPECT_THROW(p.get<int>("no_such_parameter"), std::logic_error);
}

// Through the adapters themselves: a stage run with no parameters and one run with every
// declared default written out make the same records.
TEST(StageDefaults, ARunWithEveryDefaultWrittenOutMakesTheSameRecordsAsOneWithNone) {
  test::ScratchDirectory dir("explica-stage-defaults");
  const auto content = [&](const fs::path& file) {
    const auto r = test::run_explica("records stat --json " + file.string());
    const auto at = r.output.find("\"content_hash\"");
    return at == std::string::npos ? r.output : r.output.substr(at, 60);
  };
  const auto all_defaults = [](const std::string& kind) {
    std::string flags;
    for (const ParameterSpec& spec : pipelines::find_stage_kind(kind)->parameters)
      if (!kDescribedDefaults.count(kind + "." + spec.name) && spec.name != "manifest_file" &&
          spec.name != "labels_file")
        // A text given as -p is a JSON string when it would read as a number ("0" of lapses).
        flags += " -p " + spec.name + "=" +
                 (spec.type == ParameterSpec::Type::Text ? "'\"" + spec.default_text + "\"'" : spec.default_text);
    return flags;
  };
  const fs::path a = dir.path() / "a.rec", b = dir.path() / "b.rec";
  auto r = test::run_explica("stage generate -o " + a.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_explica("stage generate -o " + b.string() + all_defaults("generate"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(content(a), content(b));

  const fs::path pa = dir.path() / "pa.rec", pb = dir.path() / "pb.rec";
  r = test::run_explica("stage solve --in problems=" + a.string() + " -o " + pa.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_explica("stage solve --in problems=" + a.string() + " -o " + pb.string() + all_defaults("solve"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(content(pa), content(pb));

  const fs::path ma = dir.path() / "ma.rec", mb = dir.path() / "mb.rec";
  r = test::run_explica("stage label --in plans=" + pa.string() + " -o " + ma.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_explica("stage label --in plans=" + pa.string() + " -o " + mb.string() + all_defaults("label"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(content(ma), content(mb));
}

// Values at, just inside and just outside each bound of the crf layer's table.
std::vector<std::string> probes(const crf::TrainerOptionRange& r) {
  std::vector<std::string> out = {"nan", "inf", "-inf", "-1", "0", "1", "0.5", "1e300"};
  const auto text = [&](double v) { return r.integer ? std::to_string(static_cast<long long>(v)) : fmt::format("{}", v); };
  out.push_back(text(r.min));
  out.push_back(r.integer ? text(r.min - 1) : fmt::format("{}", std::nextafter(r.min, -1e300)));
  if (r.max != std::numeric_limits<double>::max()) {
    out.push_back(text(r.max));
    out.push_back(r.integer ? text(r.max + 1) : fmt::format("{}", std::nextafter(r.max, 1e300)));
  }
  return out;
}

TEST(TrainerRanges, ThePipelinesTableAndTheTrainerAgreeOnEveryValue) {
  const auto specs = pipelines::trainer_parameters();
  for (const auto& range : crf::trainer_option_ranges()) {
    const ParameterSpec* spec = pipelines::find_parameter(specs, range.name);
    ASSERT_NE(spec, nullptr) << range.name << " is in crf's table but not a train parameter";
    for (const std::string& value : probes(range)) {
      const bool pipeline_accepts = !spec->problem(pipelines::parameter_value_from_text(value));
      bool trainer_accepts = true;
      crf::TrainerOptions options;
      try {
        crf::set_trainer_option(options, range.name, value);
      } catch (const std::invalid_argument&) {
        trainer_accepts = false;
      }
      EXPECT_EQ(pipeline_accepts, trainer_accepts)
          << range.name << " = " << value << ": the pipeline " << (pipeline_accepts ? "accepts" : "refuses")
          << " it (" << spec->allowed() << "), the trainer " << (trainer_accepts ? "accepts" : "refuses") << " it";
    }
  }
  // The case the issue named: num_memories 500 is the trainer's to take (1..1024), so the
  // pipeline takes it too.
  EXPECT_FALSE(pipelines::find_parameter(specs, "num_memories")->problem(formats::Json(500)));
  EXPECT_TRUE(pipelines::find_parameter(specs, "num_memories")->problem(formats::Json(1025)));
}

TEST(TrainerRanges, TheDefaultsExplicaStagesShowsAreTheTrainersOwn) {
  const crf::TrainerOptions defaults;
  for (const ParameterSpec& spec : pipelines::trainer_parameters())
    EXPECT_EQ(spec.default_text, crf::trainer_option_value(defaults, spec.name)) << spec.name;
}

}  // namespace
}  // namespace explica
