// Exact JSON types in every JSON explica reads (issue 24, item 4; formats/json_fields.hpp): where
// an integer is meant only a JSON integer (1.5 and 2.0 refused, never truncated), where a string
// is meant only a string, and only well-formed UTF-8, each refusal naming the file, the field and
// what was found.  One test per reader: the labeling journal, dataset manifests, history lines,
// run-cache entries, the stat cache, key-folder registries, blocks dataset manifests.  Request
// bodies are in serve_test.cpp, label files in tests/formats/label_files_test.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "formats/dataset_manifest.hpp"
#include "formats/json_fields.hpp"
#include "pipelines/security/key_folder.hpp"
#include "pipelines/security/key_material.hpp"
#include "pipelines/serve/label_journal.hpp"
#include "pipelines/versioning/file_hash.hpp"
#include "pipelines/versioning/history_log.hpp"
#include "pipelines/versioning/run_cache.hpp"
#include "pipelines/versioning/stat_cache.hpp"
#include "pipelines/errors/errors.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

namespace explica {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;
namespace vs = pipelines::versioning;

void replace(std::string& text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " in " << text;
  text.replace(at, from.size(), to);
}

// The message of what `f` throws (of type E), or "" when it throws nothing.
template <class E, class F>
std::string refusal(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

TEST(JsonTypes, JournalStepMustBeAnExactInteger) {
  using pipelines::serve::parse_journal_line;
  const std::string head = R"({"event":"label","annotator":"ann","plan_id":"p","current":["START"],"next":[],"step":)";
  EXPECT_EQ(parse_journal_line(head + "3}", "j", 1).step, 3u);
  auto msg = refusal<std::invalid_argument>([&] { parse_journal_line(head + "1.5}", "labels.journal", 4); });
  EXPECT_NE(msg.find("labels.journal:4: field 'step' must be a whole number"), std::string::npos) << msg;
  EXPECT_NE(msg.find("found the real 1.5"), std::string::npos) << msg;
  msg = refusal<std::invalid_argument>([&] { parse_journal_line(head + "2.0}", "labels.journal", 4); });
  EXPECT_NE(msg.find("field 'step'"), std::string::npos) << msg;
  msg = refusal<std::invalid_argument>(
      [&] { parse_journal_line(R"({"event":"join","annotator":5,"token_digest":"x"})", "labels.journal", 2); });
  EXPECT_NE(msg.find("labels.journal:2: field 'annotator' must be a string, found the integer 5"), std::string::npos)
      << msg;
  msg = refusal<std::invalid_argument>(
      [&] { parse_journal_line("{\"event\":\"join\",\"annotator\":\"a\xff\",\"token_digest\":\"x\"}", "j", 2); });
  EXPECT_NE(msg.find("j:2: field 'annotator': not valid UTF-8 (byte 30 is 0xFF)"), std::string::npos) << msg;
}

const std::string kManifest = R"({"pipeline":"q","steps":{"model":{"stage":"train","stage_version":2,"run_id":"r",)"
                              R"("output":"model.rec","content_hash":"c","record_count":7,"seconds":0.5,"file_hash":"f"}}})";

TEST(JsonTypes, ManifestFieldsHaveExactTypes) {
  const auto m = formats::DatasetManifest::parse(kManifest, "out/manifest.json");
  EXPECT_EQ(m.steps.at("model").stage_version, 2);
  EXPECT_EQ(m.steps.at("model").record_count, 7u);
  std::string t = kManifest;
  replace(t, "\"stage_version\":2", "\"stage_version\":2.5");
  auto msg = refusal<std::runtime_error>([&] { formats::DatasetManifest::parse(t, "out/manifest.json"); });
  EXPECT_NE(msg.find("out/manifest.json: field 'steps.model.stage_version' must be an integer"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("found the real 2.5"), std::string::npos) << msg;
  t = kManifest;
  replace(t, "\"record_count\":7", "\"record_count\":-7");
  msg = refusal<std::runtime_error>([&] { formats::DatasetManifest::parse(t, "m.json"); });
  EXPECT_NE(msg.find("field 'steps.model.record_count' must be a whole number"), std::string::npos) << msg;
  t = kManifest;
  replace(t, "\"file_hash\":\"f\"", "\"file_hash\":12");
  msg = refusal<std::runtime_error>([&] { formats::DatasetManifest::parse(t, "m.json"); });
  EXPECT_NE(msg.find("field 'steps.model.file_hash' must be a string, found the integer 12"), std::string::npos) << msg;
  t = kManifest;
  replace(t, "\"stage\":\"train\"", "\"stage\":\"tr\xe2\x82\"");
  msg = refusal<std::runtime_error>([&] { formats::DatasetManifest::parse(t, "m.json"); });
  EXPECT_NE(msg.find("field 'steps.model.stage': not valid UTF-8"), std::string::npos) << msg;
}

const std::string kHistory = R"({"version":1,"time":"t","pipeline":"q","changes":[],"steps":{"model":{"stage":"train",)"
                             R"("stage_version":2,"run_id":"r","output":"model.rec","file_hash":"f","content_hash":"c",)"
                             R"("record_count":7,"action":"ran","parameters":{}}}})";

TEST(JsonTypes, HistoryLinesHaveExactTypes) {
  EXPECT_EQ(vs::HistoryLog::parse(kHistory + "\n", "log.jsonl").versions.at(0).steps.at("model").stage_version, 2);
  std::string t = kHistory;
  replace(t, "\"version\":1", "\"version\":1.5");
  auto msg = refusal<cli::InputError>([&] { vs::HistoryLog::parse(kHistory + "\n" + t + "\n", "log.jsonl"); });
  EXPECT_NE(msg.find("log.jsonl:2: field 'version' must be an integer"), std::string::npos) << msg;
  t = kHistory;
  replace(t, "\"run_id\":\"r\"", "\"run_id\":[]");
  msg = refusal<cli::InputError>([&] { vs::HistoryLog::parse(t + "\n", "log.jsonl"); });
  EXPECT_NE(msg.find("log.jsonl:1: field 'steps.model.run_id' must be a string, found a list"), std::string::npos) << msg;
  t = kHistory;
  replace(t, "\"time\":\"t\"", "\"time\":\"\xc0\xaf\"");  // an overlong '/'
  msg = refusal<cli::InputError>([&] { vs::HistoryLog::parse(t + "\n", "log.jsonl"); });
  EXPECT_NE(msg.find("log.jsonl:1: field 'time': not valid UTF-8"), std::string::npos) << msg;
}

TEST(JsonTypes, ARunCacheEntryOfTheWrongTypesIsAsIfAbsent) {
  test::ScratchDirectory scratch("explica-json-types");
  const vs::RunCache runs(scratch.path());
  const vs::RunCacheEntry entry{"r", "q", "model", "train", 2, "f", "c", 7, ""};
  runs.put(entry);
  ASSERT_TRUE(runs.find("r", "q", "model"));
  const fs::path file = runs.entry_path(vs::RunCache::key("r", "q", "model"));
  std::string t = slurp(file);
  replace(t, "\"stage_version\":2", "\"stage_version\":2.5");
  fs::remove(file);
  { std::ofstream(file, std::ios::binary) << t; }
  EXPECT_FALSE(runs.find("r", "q", "model")) << "2.5 is damage (the step reruns), not version 2";
  const auto msg = refusal<formats::JsonFieldError>([&] { vs::RunCache::parse_entry(t, "entry.json"); });
  EXPECT_NE(msg.find("entry.json: field 'stage_version' must be an integer (written without a fraction), found the real 2.5"), std::string::npos)
      << msg;
}

TEST(JsonTypes, AStatCacheEntryWithARealIsNotTrusted) {
  test::ScratchDirectory scratch("explica-json-types");
  const fs::path output = scratch.path() / "a.rec";
  { std::ofstream(output, std::ios::binary) << "twelve bytes"; }
  const fs::path cache = scratch.path() / "stat-cache.json";
  const std::string hash = vs::file_hash(output);
  {
    vs::StatCache stat(cache);
    stat.record(output, hash);
    stat.save();
  }
  // The entry as saved, with its size written as 12.5 and a wrong hash: were 12.5 truncated to
  // 12, the stat would match and the wrong hash be trusted.
  auto j = formats::Json::parse(slurp(cache));
  ASSERT_EQ(j.size(), 1u);
  auto& e = j.begin().value();
  e[0] = 12.5;
  e[4] = e[1].get<std::int64_t>() + 1'000'000'000;  // hashed long after the write: not racy
  e[5] = "0123456789abcdef0123456789abcdef";
  fs::remove(cache);
  { std::ofstream(cache, std::ios::binary) << j.dump(); }
  vs::StatCache stat(cache);
  EXPECT_EQ(stat.hash(output), hash) << "the entry was dropped and the file hashed again";
  const auto entries = vs::StatCache::parse(j.dump(), "stat-cache.json");
  EXPECT_TRUE(entries.empty());
}

TEST(JsonTypes, AKeyFolderRegistryWithARealSerialIsRefusedNamingTheField) {
  test::ScratchDirectory scratch("explica-json-types");
  const fs::path keys = scratch.path() / "keys";
  security::init_key_folder(keys, {{"alpha", security::Role::Peer}}, {});
  const fs::path registry = keys / "ca" / "identities.json";
  std::string t = slurp(registry);
  EXPECT_EQ(security::check_key_registry(t, registry), 1u);
  std::string damaged = t;
  replace(damaged, "\"serial\": 3", "\"serial\": 3.5");
  { std::ofstream(registry, std::ios::binary | std::ios::trunc) << damaged; }
  auto msg = refusal<security::SecurityError>(
      [&] { security::add_identity(keys, {"beta", security::Role::Peer}, {}); });
  EXPECT_NE(msg.find(registry.string() + ": field 'identities[0].serial' must be a whole number"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("found the real 3.5"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(keys / "beta")) << "nothing was made from a damaged registry";
  damaged = t;
  replace(damaged, "\"name\": \"alpha\"", "\"name\": 1");
  msg = refusal<security::SecurityError>([&] { security::check_key_registry(damaged, registry); });
  EXPECT_NE(msg.find("field 'identities[0].name' must be a string, found the integer 1"), std::string::npos) << msg;
}

TEST(JsonTypes, ABlocksManifestSeedMustBeAnExactInteger) {
  test::ScratchDirectory scratch("explica-json-types");
  std::string t = slurp(fs::path(EXPLICA_SOURCE_DIR) / "datasets/blocks/manifest.json");
  const auto at = t.find("\"generator_seed\":");
  ASSERT_NE(at, std::string::npos);
  const auto end = t.find_first_of(",}", at);
  t.replace(at, end - at, "\"generator_seed\":1.5");
  const fs::path manifest = scratch.path() / "manifest.json";
  { std::ofstream(manifest, std::ios::binary) << t; }
  const auto r = test::run_explica("generate --from-manifest " + manifest.string() + " -o " +
                                   (scratch.path() / "p.rec").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("field 'problems[0].generator_seed' must be a whole number"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace explica
