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
  // What planner::load_task does, with the domain parsed once for its run of problems.
  const std::string domain_file = problem.domain_name + "/domain.pddl";
  formats::ContentHasher domain_hasher;
  domain_hasher.update(problem.domain_pddl);
  domain_hasher.update("\0", 1);
  domain_hasher.update(domain_file);
  std::string domain_key = domain_hasher.hex_digest();
  if (!domain_ || domain_key != domain_key_) {
    domain_.reset();
    domain_ = std::make_shared<const planner::Domain>(planner::parse_domain(problem.domain_pddl, domain_file));
    domain_key_ = std::move(domain_key);
  }
  const planner::Problem parsed = planner::parse_problem(problem.problem_pddl, problem.problem_id + ".pddl", *domain_);
  auto task = std::make_shared<const planner::Task>(planner::ground(*domain_, parsed));
  entries_.emplace_front(key, task);
  if (entries_.size() > capacity_) entries_.pop_back();
  return task;
}

}  // namespace explica::stages
