#include <fstream>

#include "formats/json_view.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/blocks/blocks_generator.hpp"
#include "stages/blocks/blocks_world.hpp"
#include "stages/generate.hpp"

namespace explica::pipelines {

StageKind generate_stage_kind() {
  StageKind k;
  k.name = "generate";
  k.version = 1;
  k.summary = "random problems of a built-in domain (rover, heavy blocks), drawn by seed; no input";
  k.inputs = {};
  k.output_type = "Problem";
  k.parameters_help =
      "    domain (rover): rover | blocks;  count (100);  seed (1);  first_index (0)\n"
      "    rover: width (4), height (4), min_hidden (1), max_hidden (3), variants_per_layout (1),\n"
      "           min/max_resources (1/3), min/max_storage (1/3), min/max_observations (1/3)\n"
      "    blocks: min_height (3), max_height (3), min/max_extra_blocks (0/2), min/max_heavy (1/2), heavy_lift_cost (4)\n"
      "    manifest_file + split (train|test): the committed blocks sets (datasets/blocks/manifest.json) instead";
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::GenerateParameters s;
    s.domain = p.get<std::string>("domain", "rover");
    s.count = p.get<std::uint64_t>("count", 100);
    s.seed = p.get<std::uint64_t>("seed", 1);
    s.first_index = p.get<std::uint64_t>("first_index", 0);
    auto& r = s.rover;
    r.width = p.get<int>("width", r.width);
    r.height = p.get<int>("height", r.height);
    r.min_hidden = p.get<int>("min_hidden", r.min_hidden);
    r.max_hidden = p.get<int>("max_hidden", r.max_hidden);
    r.variants_per_layout = p.get<int>("variants_per_layout", r.variants_per_layout);
    r.min_resources = p.get<int>("min_resources", r.min_resources);
    r.max_resources = p.get<int>("max_resources", r.max_resources);
    r.min_storage = p.get<int>("min_storage", r.min_storage);
    r.max_storage = p.get<int>("max_storage", r.max_storage);
    r.min_observations = p.get<int>("min_observations", r.min_observations);
    r.max_observations = p.get<int>("max_observations", r.max_observations);
    auto& b = s.blocks;
    b.min_height = p.get<int>("min_height", b.min_height);
    b.max_height = p.get<int>("max_height", b.max_height);
    b.min_extra_blocks = p.get<int>("min_extra_blocks", b.min_extra_blocks);
    b.max_extra_blocks = p.get<int>("max_extra_blocks", b.max_extra_blocks);
    b.min_heavy = p.get<int>("min_heavy", b.min_heavy);
    b.max_heavy = p.get<int>("max_heavy", b.max_heavy);
    b.heavy_lift_cost = p.get<int>("heavy_lift_cost", b.heavy_lift_cost);
    const std::string manifest = p.get<std::string>("manifest_file", "");
    const std::string split = p.get<std::string>("split", "");
    p.finish();
    if (!manifest.empty()) {
      std::ifstream in(manifest);
      if (!in) throw cli::InputError("generate: cannot read " + manifest);
      const auto j = formats::Json::parse(in, nullptr, false);
      if (j.is_discarded() || !j.contains("problems")) throw cli::InputError(manifest + ": not a blocks manifest");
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
