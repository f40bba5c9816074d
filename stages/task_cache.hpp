#pragma once
// Grounded tasks of the problems a stage meets, kept for the next records: permutations and
// candidate plans of one problem arrive together, and grounding is the costly part of
// featurizing a short plan.  Bounded (least recently used out), so memory stays flat.  The
// parsed domain of the last domain text is kept too: permuted copies of a problem all share it.
//
// A permuted copy (the permute stage) is its source problem with object names exchanged.  Such a
// copy is not grounded again: the cache keeps each problem's *shape* (the problem with every
// object but the domain's constants replaced by its position, planner/task.hpp rename_objects),
// and a new problem of a known shape gets the grounded task of that shape renamed, which is the
// task grounding would give, at a third of the cost (featurize on the blocks corpus, 7,215
// copies of 23 problems).
#include <list>
#include <memory>
#include <string>

#include "formats/records.hpp"
#include "planner/pddl/model.hpp"
#include "planner/task.hpp"

namespace explica::stages {

// A problem's task, and the task its shape was grounded for: `task` itself, or the source problem
// `task` was renamed from.  Both have the same fact and operator ids, so data computed from ids
// alone (exact goal distances) can be kept with `shape` and shared by every copy.
struct CachedTask {
  std::shared_ptr<const planner::Task> task;
  std::shared_ptr<const planner::Task> shape;
};

class TaskCache {
 public:
  explicit TaskCache(std::size_t capacity = 16) : capacity_(capacity) {}
  // Throws planner::PddlError (naming problem_id) when the problem does not parse or ground.
  std::shared_ptr<const planner::Task> get(const formats::Problem& problem) { return lookup(problem).task; }
  CachedTask lookup(const formats::Problem& problem);

  // How the tasks handed out were made (for tests and benchmarks).
  std::size_t grounded() const { return grounded_; }
  std::size_t renamed() const { return renamed_; }

 private:
  using Entries = std::list<std::pair<std::string, CachedTask>>;  // most recent first
  const CachedTask* find(Entries& entries, const std::string& key);
  void remember(Entries& entries, std::string key, CachedTask task);

  std::size_t capacity_;
  Entries entries_;  // by the hash of the domain and problem texts
  Entries shapes_;   // by the hash of the domain text and the problem's shape
  std::string domain_key_;  // hash of the domain text and its file name
  std::shared_ptr<const planner::Domain> domain_;
  std::size_t grounded_ = 0, renamed_ = 0;
};

}  // namespace explica::stages
