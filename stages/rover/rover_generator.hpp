#pragma once
// Random rover problems (paper Sec. V.A.1): a W×H grid; |RE|, |ST|, |OB| uniform in their
// ranges (1..3 by default) with |RE| raised to |ST| when smaller; the number of hidden goals
// uniform in min_hidden..max_hidden; rover, RE, ST, OB and hidden goals on distinct cells.
//
// Problem k of a stream depends only on (parameters, seed, k): it is drawn from its own
// std::mt19937_64 seeded with derived_seed(seed, group of k), so a longer corpus extends a
// shorter one.  Draw order inside a group: |RE|, |ST|, |OB|, a shuffle of all cells (rover,
// then RE, ST, OB in that order take the first cells); then per variant the hidden-goal count
// and a shuffle of the free cells (hidden goals take the first).
//
// variants_per_layout > 1 makes groups of problems that share the public layout and G and
// differ only in their hidden goals (Fig. 4's candidate plans): they share group_id and the
// "candidate_set" attribute.
#include <cstdint>
#include <string>

#include "formats/records.hpp"
#include "stages/rover/rover_layout.hpp"

namespace explica::stages::rover {

struct RoverGeneratorParameters {
  int width = 4;
  int height = 4;
  int min_resources = 1, max_resources = 3;
  int min_storage = 1, max_storage = 3;
  int min_observations = 1, max_observations = 3;
  int min_hidden = 1, max_hidden = 3;
  int variants_per_layout = 1;

  // Throws std::invalid_argument for empty ranges or a grid too small for the largest draw.
  void check() const;
  std::string to_json() const;
};

class RoverProblemGenerator {
 public:
  RoverProblemGenerator(RoverGeneratorParameters parameters, std::uint64_t seed);
  // Problem number `index` (0-based) of this stream.
  formats::Problem problem(std::uint64_t index) const;
  RoverLayout layout(std::uint64_t index) const;

 private:
  RoverGeneratorParameters parameters_;
  std::uint64_t seed_;
};

}  // namespace explica::stages::rover
