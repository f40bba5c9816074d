#pragma once
// The generate stage: no input stream; `count` Problem records of a built-in domain, drawn by
// seed (stages/rover/rover_generator.hpp, stages/blocks/blocks_generator.hpp say how).  Problem
// k depends only on (domain, its parameters, seed, k), so the output is byte-reproducible and
// a larger count extends a smaller one.
#include <cstdint>
#include <string>

#include "formats/record_stream.hpp"
#include "formats/records.hpp"
#include "stages/blocks/blocks_generator.hpp"
#include "stages/rover/rover_generator.hpp"

namespace explica::stages {

struct GenerateParameters {
  std::string domain = "rover";  // "rover" | "blocks"
  std::uint64_t count = 100;
  std::uint64_t seed = 1;
  std::uint64_t first_index = 0;  // start the stream here (shards of one corpus)
  rover::RoverGeneratorParameters rover;
  blocks::BlocksGeneratorParameters blocks;

  // Canonical JSON of what determines the output (record-file header parameters).
  std::string to_json() const;
};

// Throws std::invalid_argument for an unknown domain or bad generator parameters.  Closes `out`.
void generate(formats::RecordSink<formats::Problem>& out, const GenerateParameters& parameters);

}  // namespace explica::stages
