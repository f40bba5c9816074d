#pragma once
// Grounded tasks of the problems a stage meets, kept for the next records: permutations and
// candidate plans of one problem arrive together, and grounding is the costly part of
// featurizing a short plan.  Bounded (least recently used out), so memory stays flat.  The
// parsed domain of the last domain text is kept too: permuted copies of a problem all miss the
// task cache but share their domain, whose parse was a tenth of featurizing them.
#include <list>
#include <memory>
#include <string>

#include "formats/records.hpp"
#include "planner/pddl/model.hpp"
#include "planner/task.hpp"

namespace explica::stages {

class TaskCache {
 public:
  explicit TaskCache(std::size_t capacity = 16) : capacity_(capacity) {}
  // Throws planner::PddlError (naming problem_id) when the problem does not parse or ground.
  std::shared_ptr<const planner::Task> get(const formats::Problem& problem);

 private:
  std::size_t capacity_;
  std::list<std::pair<std::string, std::shared_ptr<const planner::Task>>> entries_;  // most recent first
  std::string domain_key_;  // hash of the domain text and its file name
  std::shared_ptr<const planner::Domain> domain_;
};

}  // namespace explica::stages
