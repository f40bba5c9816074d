#pragma once
// Blocks world with heavy blocks (paper Sec. V.B) on its own abstraction: the problem as drawn
// (BlocksLayout, carried in the Problem record as the JSON attribute "blocks.layout"), states,
// and the semantics of datasets/blocks/domain.pddl, with an error naming the unmet precondition
// when an action does not apply.
//
// Block i is called names[i] in the PDDL; level l is h1 (on the table, a domain constant) or
// level_names[l - 2] ("h<l>" when empty), so a permutation of object names only rewrites
// `names` and `level_names`.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"

namespace explica::stages::blocks {

inline constexpr std::string_view kLayoutAttribute = "blocks.layout";
inline constexpr std::string_view kDomainName = "heavy-blocks";
inline constexpr std::string_view kBuildTower = "BUILD-TOWER";
inline constexpr int kMaxBlocks = 12;

struct BlocksLayout {
  std::vector<std::string> names;        // block i's PDDL name
  std::vector<std::vector<int>> stacks;  // the initial towers, bottom first; every block in one
  std::vector<int> heavy;                // heavy blocks, increasing
  int tower_height = 3;                  // the goal: some block at this level
  int heavy_lift_cost = 4;               // pick-up / unstack of a heavy block
  int light_lift_cost = 1;               // ... of a light one; put-down and stack cost 1
  std::vector<std::string> level_names;  // levels 2..n; empty = "h2".."h<n>"

  int block_count() const { return static_cast<int>(names.size()); }
  int block_named(std::string_view name) const;  // -1 when unknown (case-insensitive)
  std::string level_name(int level) const;       // level 1..n
  int level_named(std::string_view name) const;  // -1 when unknown (case-insensitive)
  bool is_heavy(int block) const;
  int lift_cost(int block) const { return is_heavy(block) ? heavy_lift_cost : light_lift_cost; }
  // Throws std::invalid_argument unless every block is in exactly one stack, names are distinct, ...
  void check() const;
};

std::string layout_to_json(const BlocksLayout& layout);
BlocksLayout layout_from_json(std::string_view json);  // throws std::invalid_argument
BlocksLayout layout_of(const formats::Problem& problem);

std::string problem_pddl(const BlocksLayout& layout, std::string_view problem_name);
std::string_view domain_pddl();  // the text of datasets/blocks/domain.pddl
std::vector<std::string> goal_atoms();  // {"(tower-built)"}: the public goal; blocks has no hidden goals

// below[i]: the block under i, kTable, or kHeld.
struct BlocksState {
  static constexpr int kTable = -1;
  static constexpr int kHeld = -2;
  std::vector<int> below;
  bool tower_declared = false;
  friend bool operator==(const BlocksState&, const BlocksState&) = default;

  bool clear(int block) const;
  int held() const;                // the held block, or -1
  int level(int block) const;      // 1 on the table; 0 when held
  bool tower_of(int height) const; // some block stands at `height`
  std::uint64_t key() const;       // a unique packing, for hash tables
};

enum class BlocksActionKind { pick_up, put_down, unstack, stack, declare_tower };

struct BlocksAction {
  BlocksActionKind kind = BlocksActionKind::pick_up;
  int block = 0;
  int other = -1;  // unstack: from; stack: onto
  int level = 0;   // unstack: level of block; stack: level of `other`; declare: the tower level
};

class BlocksPlanError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

BlocksState initial_state(const BlocksLayout& layout);
inline bool goal_reached(const BlocksState& state) { return state.tower_declared; }

BlocksAction parse_action(const BlocksLayout& layout, std::string_view text);  // throws BlocksPlanError
std::string action_text(const BlocksLayout& layout, const BlocksAction& action);
int action_cost(const BlocksLayout& layout, const BlocksAction& action);
std::string inapplicability(const BlocksLayout& layout, const BlocksState& state, const BlocksAction& action);
BlocksState apply(const BlocksLayout& layout, const BlocksState& state, const BlocksAction& action);
// Every applicable action in a fixed order (pick-up/unstack by block, put-down, stack by target,
// declare), which makes the solvers' tie-breaking deterministic.
std::vector<BlocksAction> applicable_actions(const BlocksLayout& layout, const BlocksState& state);
// s_0 .. s_N; throws BlocksPlanError naming the first bad step (1-based).
std::vector<BlocksState> simulate(const BlocksLayout& layout, const std::vector<std::string>& actions);

}  // namespace explica::stages::blocks
