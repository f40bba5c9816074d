#pragma once
// Packs a State (one bit per fluent fact) into fewer bits for the state registry, and back.
//
// Most planning tasks have groups of facts of which at most one holds in any reachable state
// (blocks: "b1 is on b2, on b3, ..., on the table, or held"); Fast Downward's translator turns
// such groups into finite-domain variables.  We find them in the grounded task: a set G of facts
// is an at-most-one group when at most one of G holds initially and every operator that adds a
// fact of G also requires and deletes a fact of G (or requires the fact it adds) and adds no
// second one.  A group of k facts then takes ceil(log2(k + 1)) bits ("which one, or none")
// instead of k; facts in no group keep one bit each.  Every group is proven from the operators,
// so packing loses nothing on reachable states; pack() still checks and throws std::logic_error
// if a state breaks a group (an unreachable state handed to a registry by mistake).
//
// Groups are grown from each not-yet-covered fact in fact order: while some operator adds a group
// fact without deleting a required one, one of its required-and-deleted facts joins the group
// (depth-first over those choices, bounded); groups are then chosen largest first, each keeping
// only the facts not yet covered.  Deterministic: the same task gives the same layout.
//
// Layout: variables are laid into 64-bit words first-fit (a variable never straddles two words),
// so unpacking a variable is one shift and mask.
//
//   StatePacker packer(task);
//   std::vector<std::uint64_t> buf(packer.num_words());
//   packer.pack(state, buf.data());
//   State back(task.num_facts());
//   packer.unpack(buf.data(), back);   // back == state
#include <cstdint>
#include <vector>

#include "planner/state.hpp"
#include "planner/task.hpp"

namespace explica::planner {

class StatePacker {
 public:
  // Finds at-most-one groups of `task` and lays out the packed words.
  explicit StatePacker(const Task& task);
  // One bit per fact, no groups (what the registry did before packing).
  static StatePacker per_fact(std::size_t num_facts);

  std::size_t num_facts() const { return num_facts_; }
  std::size_t num_words() const { return num_words_; }
  std::size_t num_bits() const { return num_bits_; }
  std::size_t num_variables() const { return vars_.size(); }
  // Facts of variable v; value i + 1 means facts[i] holds, 0 that none does.
  const std::vector<FactId>& variable_facts(std::size_t v) const { return vars_[v].facts; }

  // Writes num_words() words to `out`.  Throws std::logic_error if two facts of a group hold.
  void pack(const State& s, std::uint64_t* out) const;
  // Overwrites `out` (resized to num_facts() bits) with the state packed in `in`.
  void unpack(const std::uint64_t* in, State& out) const;

 private:
  StatePacker() = default;
  struct Variable {
    std::vector<FactId> facts;
    std::uint32_t word = 0, shift = 0;
    std::uint64_t mask = 0;
  };
  void lay_out();

  std::size_t num_facts_ = 0, num_words_ = 1, num_bits_ = 0;
  std::vector<Variable> vars_;
  bool identity_ = false;  // per-fact layout: pack and unpack copy words
};

// At-most-one groups of `task` as found above, before the cover (exposed for tests).
std::vector<std::vector<FactId>> find_at_most_one_groups(const Task& task);

}  // namespace explica::planner
