#include <fstream>

#include "formats/json_file.hpp"
#include "formats/json_view.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_world.hpp"
#include "stages/generate.hpp"

namespace explica::pipelines {

namespace {

stages::GenerateParameters read_generate_parameters(StageParameters& p, std::string& manifest, std::string& split) {
  stages::GenerateParameters s;
  s.domain = p.get<std::string>("domain");
  s.count = p.get<std::uint64_t>("count");
  s.seed = p.get<std::uint64_t>("seed");
  s.first_index = p.get<std::uint64_t>("first_index");
  auto& r = s.rover;
  r.width = p.get<int>("width");
  r.height = p.get<int>("height");
  r.min_hidden = p.get<int>("min_hidden");
  r.max_hidden = p.get<int>("max_hidden");
  r.variants_per_layout = p.get<int>("variants_per_layout");
  r.min_resources = p.get<int>("min_resources");
  r.max_resources = p.get<int>("max_resources");
  r.min_storage = p.get<int>("min_storage");
  r.max_storage = p.get<int>("max_storage");
  r.min_observations = p.get<int>("min_observations");
  r.max_observations = p.get<int>("max_observations");
  auto& b = s.blocks;
  b.min_height = p.get<int>("min_height");
  b.max_height = p.get<int>("max_height");
  b.min_extra_blocks = p.get<int>("min_extra_blocks");
  b.max_extra_blocks = p.get<int>("max_extra_blocks");
  b.min_heavy = p.get<int>("min_heavy");
  b.max_heavy = p.get<int>("max_heavy");
  b.heavy_lift_cost = p.get<int>("heavy_lift_cost");
  manifest = p.get<std::string>("manifest_file");
  split = p.optional<std::string>("split").value_or("");
  return s;
}

}  // namespace

StageKind generate_stage_kind() {
  StageKind k;
  k.name = "generate";
  k.version = 1;
  k.summary = "random problems of a built-in domain (rover, heavy blocks), drawn by seed; no input";
  k.inputs = {};
  k.output_type = "Problem";
  k.sharding = StageSharding::generated_count();  // problem i from (seed, first_index + i)
  k.parameters = {
      choice_parameter("domain", {"rover", "blocks"}, "rover", "the built-in domain"),
      integer_parameter("count", 0, kMaxCount, "100", "number of problems"),
      seed_parameter("1", "seed: same seed and parameters, same bytes"),
      integer_parameter("first_index", 0, kMaxFirstIndex, "0", "index of the first problem (shards of one corpus)"),
      integer_parameter("width", 1, 64, "4", "rover: grid width"),
      integer_parameter("height", 1, 64, "4", "rover: grid height"),
      integer_parameter("min_hidden", 0, 64, "1", "rover: fewest hidden goals"),
      integer_parameter("max_hidden", 0, 64, "3", "rover: most hidden goals"),
      integer_parameter("variants_per_layout", 1, 1'000'000, "1", "rover: problems sharing one public goal"),
      integer_parameter("min_resources", 1, 8, "1", "rover: fewest resources"),
      integer_parameter("max_resources", 1, 8, "3", "rover: most resources"),
      integer_parameter("min_storage", 1, 8, "1", "rover: fewest storage areas"),
      integer_parameter("max_storage", 1, 8, "3", "rover: most storage areas"),
      integer_parameter("min_observations", 0, 8, "1", "rover: fewest observation sites"),
      integer_parameter("max_observations", 0, 8, "3", "rover: most observation sites"),
      integer_parameter("min_height", 1, 1000, "3", "blocks: lowest tower"),
      integer_parameter("max_height", 1, 1000, "3", "blocks: highest tower"),
      integer_parameter("min_extra_blocks", 0, 1000, "0", "blocks: fewest blocks beyond the tower height"),
      integer_parameter("max_extra_blocks", 0, 1000, "2", "blocks: most blocks beyond the tower height"),
      integer_parameter("min_heavy", 0, 1000, "1", "blocks: fewest heavy blocks"),
      integer_parameter("max_heavy", 0, 1000, "2", "blocks: most heavy blocks"),
      integer_parameter("heavy_lift_cost", 1, 1'000'000, "4", "blocks: cost of lifting a heavy block (light: 1)"),
      file_parameter("manifest_file", "", "the committed blocks sets (datasets/blocks/manifest.json) instead"),
      choice_parameter("split", {"train", "test"}, "all", "with manifest_file: only this split"),
  };
  // The generators' own range checks (min <= max, at most 8 resources, ...), before any work.
  k.check_combination = [](const formats::Json& values) {
    StageParameters p("generate", values);
    std::string manifest, split;
    const stages::GenerateParameters s = read_generate_parameters(p, manifest, split);
    if (!manifest.empty()) return;
    try {
      if (s.domain == "blocks") s.blocks.check();
      else s.rover.check();
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("stage generate: ") + e.what());
    }
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    std::string manifest, split;
    const stages::GenerateParameters s = read_generate_parameters(p, manifest, split);
    p.finish();
    if (!manifest.empty()) {
      formats::Json j;
      try {
        j = formats::read_json_file(manifest);
      } catch (const formats::JsonFileError& e) {
        throw cli::InputError(std::string("generate: ") + e.what());
      }
      if (!j.is_object() || !j.contains("problems")) throw cli::InputError(manifest + ": not a blocks manifest");
      auto sink = open_sink<formats::Problem>(run.output, run.header_parameters);
      for (const auto& entry : j["problems"]) {
        if (!split.empty() && entry.value("split", "") != split) continue;
        const auto layout = stages::blocks::layout_from_json(entry.at("layout").dump());
        sink->put(stages::blocks::blocks_problem(layout, entry.at("problem_id").get<std::string>(),
                                                 entry.at("generator_seed").get<std::uint64_t>()));
      }
      sink->close();
      return;
    }
    auto sink = progress_sink<formats::Problem>(run, "generate", s.count);
    try {
      stages::generate(*sink, s);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("generate: ") + e.what());
    }
  };
  return k;
}

}  // namespace explica::pipelines
