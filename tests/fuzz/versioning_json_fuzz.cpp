// Fuzz target: text -> every reader of the versioning state explica keeps on disk: a history
// log (pipelines/versioning/history_log.hpp, JSON Lines with the torn-last-line rule), a dataset
// manifest (formats/dataset_manifest.hpp), a run-cache entry (run_cache.hpp) and the stat cache
// (stat_cache.hpp).  Expected answers to bad input: cli::InputError naming file:line (history),
// std::runtime_error naming the file (manifest), formats::JsonFieldError (run-cache entry; its
// caller treats it as absent), nothing (the stat cache drops what it cannot read).
// Findings besides crashes: an accepted history whose version numbers are not >= 1, or a torn
// tail reported while the kept bytes do not end a line.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "formats/dataset_manifest.hpp"
#include "formats/json_fields.hpp"
#include "pipelines/errors/errors.hpp"
#include "pipelines/versioning/history_log.hpp"
#include "pipelines/versioning/run_cache.hpp"
#include "pipelines/versioning/stat_cache.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace vs = explica::pipelines::versioning;
  const std::string text(explica::fuzz::as_text(data, size));
  try {
    const auto history = vs::HistoryLog::parse(text, "log.jsonl");
    for (const auto& v : history.versions)
      if (v.number < 1) {
        std::fprintf(stderr, "fuzz: history accepted version %d\n", v.number);
        std::abort();
      }
    if (history.kept_bytes > text.size() ||
        (!history.warning.empty() && history.kept_bytes > 0 && text[history.kept_bytes - 1] != '\n')) {
      std::fprintf(stderr, "fuzz: a torn tail cut inside a line\n");
      std::abort();
    }
  } catch (const explica::cli::InputError&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  try {
    explica::formats::DatasetManifest::parse(text, "manifest.json");
  } catch (const std::runtime_error&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  try {
    vs::RunCache::parse_entry(text, "entry.json");
  } catch (const explica::formats::JsonFieldError&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  try {
    vs::StatCache::parse(text, "stat-cache.json");
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  return 0;
}
