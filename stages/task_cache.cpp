#include "stages/task_cache.hpp"

#include <algorithm>
#include <map>
#include <unordered_map>
#include <unordered_set>

#include "formats/content_hash.hpp"
#include "planner/pddl/problem_writer.hpp"

namespace explica::stages {
namespace {

// The problem with its object names replaced by their positions (constants keep their names):
// problems of one shape are renamings of each other.  A shape that is not (a collision, or a
// field this key leaves out) costs nothing but a grounding: rename_objects compares every atom.
std::string shape_key(const planner::Problem& p, const planner::Domain& d, const std::string& domain_key) {
  std::unordered_set<std::string_view> constants;
  for (const auto& c : d.constants) constants.insert(c.name);
  std::unordered_map<std::string_view, std::string> canonical;
  canonical.reserve(p.objects.size());
  formats::ContentHasher h;
  h.update(domain_key);
  h.update(p.domain_name);
  h.update(p.minimize_total_cost ? "|metric" : "|none");
  for (std::size_t i = 0; i < p.objects.size(); ++i) {
    const auto& o = p.objects[i];
    std::string name = constants.count(o.name) ? o.name : "#" + std::to_string(i);
    h.update("|o ");
    h.update(name);
    h.update(" ");
    h.update(o.type);
    canonical.emplace(o.name, std::move(name));
  }
  auto atom = [&](const planner::GroundAtom& a) {
    h.update("(");
    h.update(a.predicate);
    for (const auto& arg : a.args) {
      h.update(" ");
      const auto it = canonical.find(arg);
      h.update(it == canonical.end() ? arg : it->second);
    }
    h.update(")");
  };
  h.update("|init");
  for (const auto& a : p.init) atom(a);
  h.update("|goal");
  for (const auto& l : p.goal) {
    h.update(l.negated ? "-" : "+");
    atom(l.atom);
  }
  // Function values are keyed by their printed atom: in shape order, not name order.
  std::vector<std::string> functions;
  if (!p.function_values.empty()) {
    const std::map<std::string, std::string> to_canonical(canonical.begin(), canonical.end());
    for (const auto& [function, value] : p.function_values)
      functions.push_back(planner::rename_atom_text(function, to_canonical) + "=" + std::to_string(value));
  }
  std::sort(functions.begin(), functions.end());
  h.update("|functions");
  for (const auto& f : functions) {
    h.update(f);
    h.update("\n");
  }
  return h.hex_digest();
}

}  // namespace

const CachedTask* TaskCache::find(Entries& entries, const std::string& key) {
  for (auto it = entries.begin(); it != entries.end(); ++it) {
    if (it->first != key) continue;
    entries.splice(entries.begin(), entries, it);
    return &entries.front().second;
  }
  return nullptr;
}

void TaskCache::remember(Entries& entries, std::string key, CachedTask task) {
  entries.emplace_front(std::move(key), std::move(task));
  if (entries.size() > capacity_) entries.pop_back();
}

CachedTask TaskCache::lookup(const formats::Problem& problem) {
  // The domain text is hashed once: its key is part of the problem's.
  const std::string domain_file = problem.domain_name + "/domain.pddl";
  formats::ContentHasher domain_hasher;
  domain_hasher.update(problem.domain_pddl);
  domain_hasher.update("\0", 1);
  domain_hasher.update(domain_file);
  std::string domain_key = domain_hasher.hex_digest();
  formats::ContentHasher hasher;
  hasher.update(domain_key);
  hasher.update(problem.problem_pddl);
  std::string key = hasher.hex_digest();
  if (const CachedTask* cached = find(entries_, key)) return *cached;
  // What planner::load_task does, with the domain parsed once for its run of problems.
  if (!domain_ || domain_key != domain_key_) {
    domain_.reset();
    domain_ = std::make_shared<const planner::Domain>(planner::parse_domain(problem.domain_pddl, domain_file));
    domain_key_ = std::move(domain_key);
  }
  auto parsed = std::make_shared<const planner::Problem>(
      planner::parse_problem(problem.problem_pddl, problem.problem_id + ".pddl", *domain_));
  std::string shape = shape_key(*parsed, *domain_, domain_key_);
  CachedTask made;
  if (const CachedTask* base = find(shapes_, shape)) {
    if (auto renamed = planner::rename_objects(*base->task, parsed)) {
      made = {std::make_shared<const planner::Task>(std::move(*renamed)), base->task};
      ++renamed_;
    }
  }
  if (!made.task) {
    auto task = std::make_shared<const planner::Task>(planner::ground(*domain_, *parsed));
    made = {task, task};
    ++grounded_;
    remember(shapes_, std::move(shape), made);
  }
  remember(entries_, std::move(key), made);
  return made;
}

}  // namespace explica::stages
