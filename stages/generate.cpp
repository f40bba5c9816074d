#include "stages/generate.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace explica::stages {

std::string GenerateParameters::to_json() const {
  nlohmann::ordered_json j;
  j["stage"] = "generate";
  j["domain"] = domain;
  j["count"] = count;
  j["seed"] = seed;
  j["first_index"] = first_index;
  if (domain == "rover") j["rover"] = nlohmann::ordered_json::parse(rover.to_json());
  if (domain == "blocks") j["blocks"] = nlohmann::ordered_json::parse(blocks.to_json());
  return j.dump();
}

void generate(formats::RecordSink<formats::Problem>& out, const GenerateParameters& parameters) {
  if (parameters.domain == "rover") {
    const rover::RoverProblemGenerator generator(parameters.rover, parameters.seed);
    for (std::uint64_t k = 0; k < parameters.count; ++k) out.put(generator.problem(parameters.first_index + k));
  } else if (parameters.domain == "blocks") {
    const blocks::BlocksProblemGenerator generator(parameters.blocks, parameters.seed);
    for (std::uint64_t k = 0; k < parameters.count; ++k) out.put(generator.problem(parameters.first_index + k));
  } else {
    throw std::invalid_argument("generate: unknown domain '" + parameters.domain + "' (rover or blocks)");
  }
  out.close();
}

}  // namespace explica::stages
