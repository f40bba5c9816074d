#include "stages/task_cache.hpp"

#include "formats/content_hash.hpp"

namespace explica::stages {

std::shared_ptr<const planner::Task> TaskCache::get(const formats::Problem& problem) {
  formats::ContentHasher hasher;
  hasher.update(problem.domain_pddl);
  hasher.update("\0", 1);
  hasher.update(problem.problem_pddl);
  const std::string key = hasher.hex_digest();
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->first != key) continue;
    entries_.splice(entries_.begin(), entries_, it);
    return entries_.front().second;
  }
  auto task = std::make_shared<const planner::Task>(planner::load_task(
      problem.domain_pddl, problem.domain_name + "/domain.pddl", problem.problem_pddl, problem.problem_id + ".pddl"));
  entries_.emplace_front(key, task);
  if (entries_.size() > capacity_) entries_.pop_back();
  return task;
}

}  // namespace explica::stages
