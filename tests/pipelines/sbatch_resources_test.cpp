// The one table of Slurm resource keys (pipelines/runner/slurm_resources.hpp), without a cluster:
// what each attempt asks for (lists per attempt, retry factors, the computed default), Slurm's
// formats refused as Slurm would, and every key reaching each consumer — a --slurm-KEY flag in
// `explica run --help` and a [steps.slurm] key the loader takes.  (The cluster tests,
// slurm_cluster_test.cpp, check that the values reach sbatch and what Slurm makes of them.)
#include <gtest/gtest.h>

#include <fstream>

#include "pipelines/runner/slurm_resources.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

namespace explica::test {
namespace {

using pipelines::SlurmResources;

SlurmResources resources(const std::string& table_json) {
  return SlurmResources{}.overridden_by(nlohmann::json::parse(table_json));
}

TEST(SbatchResources, EachAttemptAsksForItsListValueThenTheFactorTimesTheLast) {
  const auto r = resources(R"({"mem": ["2G", "8G"], "mem_retry_factor": 2, "time": "30", "time_retry_factor": 1.5})");
  EXPECT_EQ(r.mem_for_attempt(1, std::nullopt), "2G");
  EXPECT_EQ(r.mem_for_attempt(2, std::nullopt), "8G");
  EXPECT_EQ(r.mem_for_attempt(3, std::nullopt), "16384M");
  EXPECT_EQ(r.mem_for_attempt(4, std::nullopt), "32768M");
  EXPECT_EQ(r.time_for_attempt(1), "30");
  EXPECT_EQ(r.time_for_attempt(2), "00:45:00");
  EXPECT_EQ(r.time_for_attempt(3), "01:07:30");
}

TEST(SbatchResources, WithoutMemTheDefaultIsScaledAndWithoutTimeThereIsNone) {
  const auto r = resources(R"({"mem_retry_factor": 3, "time_retry_factor": 2})");
  EXPECT_EQ(r.mem_for_attempt(1, 320), "320M");
  EXPECT_EQ(r.mem_for_attempt(2, 320), "960M");
  EXPECT_EQ(r.mem_for_attempt(1, std::nullopt), std::nullopt);
  EXPECT_EQ(r.time_for_attempt(2), std::nullopt) << "the cluster's default time cannot be scaled";
  // A factor of 1 (the default) leaves the user's text as written on every attempt.
  EXPECT_EQ(resources(R"({"mem": "4G", "time": "UNLIMITED"})").mem_for_attempt(5, 100), "4G");
  EXPECT_EQ(resources(R"({"time": "UNLIMITED", "time_retry_factor": 2})").time_for_attempt(3), "UNLIMITED");
}

TEST(SbatchResources, SlurmFormatsAsSlurmReadsThem) {
  EXPECT_EQ(pipelines::slurm_memory_mb("500"), 500u);
  EXPECT_EQ(pipelines::slurm_memory_mb("2G"), 2048u);
  EXPECT_EQ(pipelines::slurm_memory_mb("1536K"), 2u);
  EXPECT_EQ(pipelines::slurm_memory_mb("1t"), 1024u * 1024);
  for (const char* bad : {"", "G", "2.5G", "-1", "4X", "2 G"})
    EXPECT_EQ(pipelines::slurm_memory_mb(bad), std::nullopt) << bad;
  EXPECT_EQ(pipelines::slurm_time_seconds("30"), 1800u);
  EXPECT_EQ(pipelines::slurm_time_seconds("30:15"), 1815u);
  EXPECT_EQ(pipelines::slurm_time_seconds("2:00:00"), 7200u);
  EXPECT_EQ(pipelines::slurm_time_seconds("1-0"), 86400u);
  EXPECT_EQ(pipelines::slurm_time_seconds("1-2:30"), 86400u + 2 * 3600 + 30 * 60);
  EXPECT_EQ(pipelines::slurm_time_seconds("infinite"), pipelines::kSlurmUnlimitedTime);
  for (const char* bad : {"", "2h", "1:2:3:4", "-5", "1-", ":30"})
    EXPECT_EQ(pipelines::slurm_time_seconds(bad), std::nullopt) << bad;
  EXPECT_EQ(pipelines::slurm_time_text(90061), "1-01:01:01");
}

TEST(SbatchResources, ValuesAreCheckedAndExtraArgumentsMayNotReplaceExplicasOwn) {
  const auto problem = [](const std::string& key, const std::string& json) {
    return pipelines::slurm_resource_problem(*pipelines::find_slurm_resource_key(key), nlohmann::json::parse(json))
        .value_or("");
  };
  EXPECT_EQ(problem("mem", R"(["2G", "8G"])"), "");
  EXPECT_NE(problem("mem", R"([])").find("non-empty list"), std::string::npos);
  EXPECT_NE(problem("mem", R"("lots")").find("not a Slurm memory size"), std::string::npos);
  EXPECT_NE(problem("cpus", "0").find("[1, 4096]"), std::string::npos);
  EXPECT_NE(problem("mem_retry_factor", "0.5").find("[1, 100]"), std::string::npos);
  EXPECT_NE(problem("qos", R"("")").find("non-empty string"), std::string::npos);
  EXPECT_EQ(problem("extra", R"(["--exclusive", "--mail-type=END,FAIL"])"), "");
  EXPECT_NE(problem("extra", R"("exclusive")").find("starting with '-'"), std::string::npos);
  for (const char* own : {R"("--array=0-3")", R"("--output=x")", R"("--wrap=true")", R"("-J")"})
    EXPECT_NE(problem("extra", own).find("explica sets"), std::string::npos) << own;
}

// Every key of the table is a flag of `explica run` (with its help) and a key [steps.slurm] takes.
TEST(SbatchResources, EveryKeyIsAFlagAndAStepTableKey) {
  const auto help = run_explica("run --help");
  ScratchDirectory dir("explica-sbatch-resources");
  for (const auto& key : pipelines::slurm_resource_keys()) {
    EXPECT_NE(help.output.find(key.flag()), std::string::npos) << key.flag() << " missing from run --help";
    const std::string value = key.form == pipelines::SlurmResourceKey::Form::Count    ? "2"
                              : key.form == pipelines::SlurmResourceKey::Form::Factor ? "1.5"
                              : key.form == pipelines::SlurmResourceKey::Form::Arguments ? "[\"--exclusive\"]"
                              : key.key == "mem"                                      ? "\"2G\""
                              : key.key == "time"                                     ? "\"30\""
                                                                                      : "\"x\"";
    const auto pipeline = dir.path() / (key.key + ".toml");
    std::ofstream(pipeline) << "name = \"p\"\noutput_dir = \"out\"\n[[steps]]\nid = \"problems\"\nstage = \"generate\"\n"
                            << "[steps.slurm]\n" << key.key << " = " << value << "\n";
    const auto r = run_explica("run " + pipeline.string() + " --slurm --dry-run");
    EXPECT_EQ(r.exit_code, 0) << key.key << ": " << r.output;
  }
}

}  // namespace
}  // namespace explica::test
