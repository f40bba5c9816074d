// Fuzz target: pipeline TOML (pipelines/runner/pipeline_definition.hpp) -> load_pipeline, which parses
// the TOML, follows `include`, expands every `foreach` into steps and checks each step's stage,
// inputs and reports; then the `--set STEP.KEY=VALUE` overrides written after a line that is
// exactly "#### overrides" (one a line, a TOML comment so seeds stay valid TOML).  Nothing runs.
// The TOML is written to pipeline.toml in a per-process folder, so `include = "pipeline.toml"`
// (a pipeline including itself) is one short mutation away.  cli::InputError is the expected
// answer to a broken definition.
#include <cstdint>
#include <filesystem>
#include <string>

#include "pipelines/commands/command_registry.hpp"
#include "pipelines/runner/pipeline_definition.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

const std::filesystem::path& folder() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("explica-fuzz-pipeline-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::pipelines;
  const auto parts = explica::fuzz::split_parts(explica::fuzz::as_text(data, size), "#### overrides", 2);
  const std::filesystem::path path = folder() / "pipeline.toml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(parts[0].data(), static_cast<std::streamsize>(parts[0].size()));
  }
  try {
    PipelineDefinition pipeline = load_pipeline(path);
    for (const auto& step : pipeline.steps) (void)pipeline.find(step.id);
    if (parts.size() > 1) {
      std::string_view rest = parts[1];
      for (int n = 0; !rest.empty() && n < 16; ++n) {
        const auto eol = rest.find('\n');
        const std::string line(rest.substr(0, eol));
        rest = eol == std::string_view::npos ? std::string_view() : rest.substr(eol + 1);
        try {
          apply_override(pipeline, line);
        } catch (const explica::cli::InputError&) {
        }
      }
    }
    for (const auto& step : pipeline.steps) (void)step.parameters.dump();
  } catch (const explica::cli::InputError&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  return 0;
}
