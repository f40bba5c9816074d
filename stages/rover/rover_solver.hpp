#pragma once
// Exact optimal plan lengths on the rover abstraction.
//
// PublicGoalDistances is |P(s)| of the paper's labeler: the optimal number of actions from s to
// the PUBLIC goal G, for every abstract state (position x loaded x resources left x storage
// filled x sites observed) at once, by one backward breadth-first search from the goal states.
// Hidden goals do not enter it, so problems that share a public layout share the table;
// RoverDistanceCache keeps one table per public layout across a corpus.
//
// optimal_plan() gives one optimal plan for G or G' (forward breadth-first search; ties broken
// by a fixed successor order: navigate to neighbours in increasing cell order, then load,
// unload, observe), so the same layout always gives the same plan.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stages/rover/rover_layout.hpp"
#include "stages/rover/rover_simulator.hpp"

namespace explica::stages::rover {

// The table holds cells * 2^(1 + |RE| + |ST| + |OB|) entries; layouts above this are refused.
inline constexpr std::uint64_t kMaxAbstractStates = std::uint64_t{1} << 24;

class PublicGoalDistances {
 public:
  static constexpr int kUnreachable = -1;
  explicit PublicGoalDistances(const RoverLayout& layout);
  int operator()(const RoverState& state) const;  // kUnreachable when G cannot be reached from state
  std::size_t state_count() const { return distance_.size(); }

 private:
  std::size_t index_of(const RoverState& state) const;
  int resource_bits_, storage_bits_, observation_bits_;
  std::vector<std::int16_t> distance_;
};

class RoverDistanceCache {
 public:
  // The table for this layout's public part, computed on first use.
  const PublicGoalDistances& distances_for(const RoverLayout& layout);
  std::size_t layouts_cached() const { return tables_.size(); }
  std::uint64_t hits() const { return hits_; }
  std::uint64_t misses() const { return misses_; }

 private:
  std::map<std::string, std::unique_ptr<PublicGoalDistances>> tables_;
  std::uint64_t hits_ = 0, misses_ = 0;
};

enum class RoverGoal { public_goal, full_goal };

// One optimal plan as action strings; nullopt when the goal is unreachable.
std::optional<std::vector<std::string>> optimal_plan(const RoverLayout& layout, RoverGoal goal);

}  // namespace explica::stages::rover
