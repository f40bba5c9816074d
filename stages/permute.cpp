#include "stages/permute.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "formats/content_hash.hpp"
#include "planner/object_roles.hpp"
#include "planner/pddl/model.hpp"
#include "planner/pddl/problem_writer.hpp"
#include "stages/portable_random.hpp"
#include "stages/task_set.hpp"

namespace explica::stages {
namespace {

using Renaming = std::map<std::string, std::string>;

bool is_name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'; }

// Renames whole name tokens inside free text (attribute values such as a layout in JSON).
std::string rename_tokens(const std::string& text, const Renaming& rename) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    if (!is_name_char(text[i])) {
      out += text[i++];
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && is_name_char(text[j])) ++j;
    const std::string token = text.substr(i, j - i);
    const auto it = rename.find(token);
    out += it == rename.end() ? token : it->second;
    i = j;
  }
  return out;
}

std::uint64_t permutation_count(const std::map<std::string, std::vector<std::string>>& by_type, std::uint64_t cap) {
  std::uint64_t n = 1;
  for (const auto& [type, names] : by_type)
    for (std::uint64_t k = 2; k <= names.size(); ++k) {
      n *= k;
      if (n > cap) return cap + 1;
    }
  return n;
}

// `before`: the source's task names (task_set_of(source's problem).names), resolved once per source.
formats::LabeledPlan renamed_copy(const formats::LabeledPlan& source, const planner::Problem& parsed,
                                  const Renaming& rename, std::uint32_t index, const std::vector<std::string>& before) {
  formats::LabeledPlan copy = source;
  formats::Problem& p = copy.plan.problem;
  const std::string source_id = source.plan.problem.problem_id;
  p.problem_id = source_id + "~p" + std::to_string(index);
  if (p.group_id.empty()) p.group_id = source_id;
  p.problem_pddl = planner::write_problem(parsed, rename);
  for (auto& atom : p.public_goal) atom = planner::rename_atom_text(atom, rename);
  for (auto& atom : p.hidden_goal) atom = planner::rename_atom_text(atom, rename);
  for (auto& kv : p.attributes) kv.value = rename_tokens(kv.value, rename);
  for (auto& action : copy.plan.actions) action = planner::rename_atom_text(action, rename);
  // Tasks named after objects (a tasks file's NAME-$k templates, stages/task_set.hpp: DELIVER-BALL4)
  // follow their objects: the set is resolved from the public goal's atoms in their order, which
  // renaming keeps, so the k-th task before is the k-th after.  Without this a renamed copy's labels
  // would name the tasks of other objects (or none of its set).  Fixed task sets (rover, blocks,
  // one task per goal predicate) are left as they are.
  const auto after = task_set_of(p).names;
  std::map<std::string, std::string> task_rename;
  if (before.size() == after.size())
    for (std::size_t k = 0; k < before.size(); ++k)
      if (before[k] != after[k]) task_rename.emplace(before[k], after[k]);
  if (!task_rename.empty()) {
    const auto rename_label = [&](std::vector<std::string>& tasks) {
      bool changed = false;
      for (auto& t : tasks)
        if (const auto it = task_rename.find(t); it != task_rename.end()) t = it->second, changed = true;
      if (changed && tasks.size() > 1) std::sort(tasks.begin(), tasks.end());
    };
    for (auto& label : copy.labels) {
      rename_label(label.current);
      rename_label(label.next);
    }
  }
  const std::string& suffix = source.plan.plan_id.substr(std::min(source.plan.plan_id.size(), source_id.size()));
  copy.plan.plan_id = p.problem_id + suffix;
  return copy;
}

}  // namespace

PermuteSummary permute(formats::RecordSource<formats::LabeledPlan>& plans,
                       formats::RecordSink<formats::LabeledPlan>& out, const PermuteParameters& parameters) {
  PermuteSummary summary;
  formats::LabeledPlan source;
  while (plans.next(source)) {
    const auto& problem = source.plan.problem;
    planner::Problem parsed;
    planner::Domain domain;
    std::set<std::string> constants;
    try {
      domain = planner::parse_domain(problem.domain_pddl, problem.domain_name + "/domain.pddl");
      parsed = planner::parse_problem(problem.problem_pddl, problem.problem_id + ".pddl", domain);
      for (const auto& c : domain.constants) constants.insert(c.name);
    } catch (const std::exception& e) {
      throw std::runtime_error("plan " + source.plan.plan_id + ": " + e.what());
    }
    // The parsed objects begin with the domain's constants; the actions name those, so renaming
    // one would change what the copy means (heavy blocks: h1 is the table's level).  Objects are
    // renamed within their role (planner/object_roles.hpp): their type in a typed domain, the
    // role inferred from argument positions in an untyped one.
    const planner::ObjectRoles roles = planner::object_roles(domain, parsed, parameters.roles == PermuteRoles::inferred);
    std::map<std::string, std::vector<std::string>> by_type;
    for (const auto& o : parsed.objects)
      if (!constants.count(o.name))
        by_type[parameters.roles == PermuteRoles::types ? o.type : roles.role_of.at(o.name)].push_back(o.name);
    if (summary.roles.empty()) {
      summary.roles = parameters.roles == PermuteRoles::types ? "renamed within PDDL types"
                      : roles.inferred ? "renamed within roles inferred from argument positions"
                                       : "renamed within PDDL types (the domain declares them)";
      summary.roles += " (" + problem.problem_id + "):";
      std::size_t shown = 0;
      for (const auto& [role, names] : by_type) {
        if (shown++ == 12) {
          summary.roles += " ...";
          break;
        }
        summary.roles += (shown > 1 ? ", " : " ") + role + " {";
        for (std::size_t k = 0; k < names.size() && k < 4; ++k) summary.roles += (k ? " " : "") + names[k];
        summary.roles += names.size() > 4 ? " ... (" + std::to_string(names.size()) + ")}" : "}";
      }
    }

    if (parameters.keep_original) out.put(source);
    const std::uint64_t available = permutation_count(by_type, parameters.per_plan) - 1;  // minus the identity
    const std::uint64_t wanted = std::min<std::uint64_t>(parameters.per_plan, available);
    std::mt19937_64 rng(derived_seed(parameters.seed, formats::hash64(source.plan.plan_id)));
    std::set<Renaming> seen;
    seen.insert(Renaming{});  // the identity, stored as "nothing renamed"
    std::uint32_t written = 0;
    const std::vector<std::string> before = task_set_of(source.plan.problem).names;
    while (written < wanted) {
      Renaming rename;
      for (const auto& [type, names] : by_type) {
        std::vector<std::string> shuffled = names;
        portable_shuffle(shuffled, rng);
        for (std::size_t k = 0; k < names.size(); ++k)
          if (names[k] != shuffled[k]) rename.emplace(names[k], shuffled[k]);
      }
      if (!seen.insert(rename).second) continue;
      out.put(renamed_copy(source, parsed, rename, ++written, before));
    }
  }
  out.close();
  return summary;
}

}  // namespace explica::stages
