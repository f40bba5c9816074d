// Problems and plans from a user's files (see import.hpp for what is checked and decided).
#include "stages/import.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "formats/bounded_text.hpp"
#include "formats/json_fields.hpp"
#include "formats/json_view.hpp"
#include "planner/pddl/model.hpp"
#include "planner/plan_file.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "stages/solve.hpp"

namespace explica::stages {

namespace {

std::string base_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

std::string at_line(const std::string& file, std::size_t line) { return file + ":" + std::to_string(line); }

// 1-based line of byte `offset` of `text`.
std::size_t line_of_offset(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n'));
}

// The line of the first `"value"` at or after `from` (nlohmann keeps no positions; a manifest is
// small and its strings are distinctive), and that occurrence's offset.
std::pair<std::size_t, std::size_t> find_quoted(const std::string& text, const std::string& value, std::size_t from) {
  const std::string quoted = formats::Json(value).dump();
  std::size_t at = text.find(quoted, from);
  if (at == std::string::npos) at = text.find(quoted);
  if (at == std::string::npos) return {1, from};
  return {line_of_offset(text, at), at};
}

// ---- the observer manifest

struct ManifestEntry {
  std::vector<std::string> public_goal;  // normalized atoms
  std::vector<std::size_t> atom_lines;
  bool has_public_goal = false;          // without the key the whole goal stays public
  std::optional<std::string> group_id;
  std::size_t line = 1;
};

std::map<std::string, ManifestEntry> read_manifest(const SourceFile& manifest) {
  const std::string& name = manifest.name;
  constexpr std::size_t kDepth = 16;
  if (const std::size_t deep = formats::json_nesting_exceeds(manifest.text, kDepth); deep != std::string::npos)
    throw ImportError(at_line(name, line_of_offset(manifest.text, deep)) + ": JSON nested deeper than " +
                      std::to_string(kDepth) + " levels");
  formats::Json j;
  try {
    j = formats::Json::parse(manifest.text);
  } catch (const nlohmann::json::parse_error& e) {
    throw ImportError(at_line(name, line_of_offset(manifest.text, e.byte > 0 ? e.byte - 1 : 0)) + ": not JSON: " +
                      formats::json_error_text(e));
  }
  auto fail = [&](std::size_t line, const std::string& what) -> ImportError { return ImportError(at_line(name, line) + ": " + what); };
  if (!j.is_object() || !j.contains("problems") || !j["problems"].is_array())
    throw fail(1, "an observer manifest is {\"problems\": [{\"problem_id\": ..., \"public_goal\": [...]}, ...]}");
  for (const auto& [key, value] : j.items())
    if (key != "problems" && !((key == "name" || key == "description") && value.is_string()))
      throw fail(find_quoted(manifest.text, key, 0).first, "unknown key '" + key + "' (expected problems, name, description)");
  std::map<std::string, ManifestEntry> entries;
  std::size_t cursor = 0;
  for (const auto& e : j["problems"]) {
    if (!e.is_object() || !e.contains("problem_id") || !e["problem_id"].is_string())
      throw fail(line_of_offset(manifest.text, cursor), "each entry of problems needs \"problem_id\" (a string)");
    const std::string id = e["problem_id"].get<std::string>();
    const auto [line, offset] = find_quoted(manifest.text, id, cursor);
    cursor = offset + 1;
    ManifestEntry entry;
    entry.line = line;
    for (const auto& [key, value] : e.items()) {
      if (key == "problem_id") continue;
      if (key == "group_id") {
        if (!value.is_string() || value.get<std::string>().empty()) throw fail(line, "group_id of '" + id + "' must be a non-empty string");
        entry.group_id = value.get<std::string>();
      } else if (key == "public_goal") {
        if (!value.is_array()) throw fail(line, "public_goal of '" + id + "' must be a list of atoms \"(p a b)\"");
        entry.has_public_goal = true;
        for (const auto& atom : value) {
          if (!atom.is_string()) throw fail(line, "public_goal of '" + id + "': an atom is a string \"(p a b)\"");
          entry.public_goal.push_back(planner::Task::normalize_name(atom.get<std::string>()));
          entry.atom_lines.push_back(find_quoted(manifest.text, atom.get<std::string>(), cursor).first);
        }
      } else {
        throw fail(line, "entry '" + id + "': unknown key '" + key + "' (expected problem_id, public_goal, group_id)");
      }
    }
    if (!entries.emplace(id, std::move(entry)).second) throw fail(line, "problem '" + id + "' listed twice");
  }
  return entries;
}

// ---- problems

std::string format_ground_atom(const planner::GroundAtom& a) { return planner::format_atom(a.predicate, a.args); }

// Each argument of an atom is an object of the predicate's declared type.
void check_atom_types(const planner::Domain& d, const std::map<std::string, std::string>& types,
                      const planner::GroundAtom& a) {
  if (a.predicate == "=") return;
  const planner::PredicateSignature* sig = d.find_predicate(a.predicate);
  if (!sig) return;  // the parser refused it already
  for (std::size_t k = 0; k < a.args.size() && k < sig->parameter_types.size(); ++k) {
    const auto it = types.find(a.args[k]);
    if (it == types.end()) continue;
    if (!d.is_subtype(it->second, sig->parameter_types[k]))
      throw ImportError(a.where.str() + ": " + format_ground_atom(a) + ": object '" + a.args[k] + "' of type " + it->second +
                        " is not a " + sig->parameter_types[k] + " (argument " + std::to_string(k + 1) + " of predicate '" +
                        a.predicate + "')");
  }
}

}  // namespace

std::string problem_id_of_file(const std::string& file_name) {
  return std::filesystem::path(file_name).stem().string();
}

ImportedProblems import_problems(const SourceFile& domain_file, const std::vector<SourceFile>& problem_files,
                                 const SourceFile* manifest_file, const ImportProblemsParameters& parameters) {
  ImportedProblems out;
  planner::Domain domain;
  try {
    domain = planner::parse_domain(domain_file.text, domain_file.name);
  } catch (const planner::PddlError& e) {
    throw ImportError(e.what());
  }
  out.warnings = domain.warnings;
  std::map<std::string, ManifestEntry> manifest;
  if (manifest_file) manifest = read_manifest(*manifest_file);
  std::map<std::string, std::pair<std::string, std::string>> id_source;  // id -> (file, where)
  for (const SourceFile& file : problem_files) {
    planner::Problem p;
    try {
      // The (:domain NAME) first: a problem of another domain is told so, not that its first
      // atom names an undefined predicate.
      const planner::SExpr root = planner::parse_sexpr(file.text, file.name);
      for (std::size_t i = 2; root.is_list && i < root.items.size(); ++i) {
        const planner::SExpr& section = root.items[i];
        if (section.head() != ":domain" || section.items.size() != 2 || section.items[1].is_list) continue;
        if (section.items[1].atom != domain.name) {
          const std::string name =
              root.items.size() > 1 && root.items[1].items.size() == 2 ? root.items[1].items[1].atom : std::string("?");
          throw ImportError(file.name + ":" + std::to_string(section.items[1].line) + ":" +
                            std::to_string(section.items[1].column) + ": problem '" + name + "' is of domain '" +
                            section.items[1].atom + "', not of '" + domain.name + "' (" + domain_file.name + ")");
        }
      }
      p = planner::parse_problem(file.text, file.name, domain);
    } catch (const planner::PddlError& e) {
      throw ImportError(e.what());
    }
    if (p.domain_name.empty())
      throw ImportError(p.name_where.str() + ": problem '" + p.name + "' names no domain (expected (:domain " + domain.name + "))");
    if (p.domain_name != domain.name)
      throw ImportError(p.domain_where.str() + ": problem '" + p.name + "' is of domain '" + p.domain_name + "', not of '" +
                        domain.name + "' (" + domain_file.name + ")");
    std::map<std::string, std::string> types;
    for (const auto& o : p.objects) types[o.name] = o.type;
    for (const auto& a : p.init) check_atom_types(domain, types, a);
    for (const auto& l : p.goal) check_atom_types(domain, types, l.atom);
    try {
      (void)planner::ground(domain, p, planner::GroundingLimits{parameters.grounding_memory_mb});
    } catch (const planner::PddlError& e) {
      throw ImportError(e.what());
    } catch (const planner::GroundingLimitError& e) {
      throw ImportError(file.name + ": " + e.what());
    }
    for (const auto& w : p.warnings) out.warnings.push_back(w);

    formats::Problem r;
    const bool by_name = parameters.id_from == ProblemIdFrom::ProblemName;
    r.problem_id = by_name ? p.name : problem_id_of_file(file.name);
    const std::string where = by_name ? p.name_where.str() : at_line(file.name, 1);
    if (r.problem_id.empty()) throw ImportError(where + ": the file name gives an empty problem_id");
    if (auto [it, fresh] = id_source.emplace(r.problem_id, std::pair{file.name, where}); !fresh)
      throw ImportError(where + ": problem_id '" + r.problem_id + "' is also that of " + it->second.second +
                        (by_name ? " (ids are the problems' names)" : " (ids are the file names without extension)"));
    r.group_id = r.problem_id;
    r.domain_name = domain.name;
    r.domain_pddl = domain_file.text;
    r.problem_pddl = file.text;
    std::vector<std::string> goal_atoms;
    for (const auto& l : p.goal)
      if (!l.negated) goal_atoms.push_back(format_ground_atom(l.atom));
    r.public_goal = goal_atoms;
    r.attributes.push_back({"import.problem_file", base_name(file.name)});
    if (const auto m = manifest.find(r.problem_id); m != manifest.end()) {
      const ManifestEntry& e = m->second;
      if (e.group_id) r.group_id = *e.group_id;
      if (e.has_public_goal) {
        std::set<std::string> known(e.public_goal.begin(), e.public_goal.end());
        for (std::size_t k = 0; k < e.public_goal.size(); ++k)
          if (std::find(goal_atoms.begin(), goal_atoms.end(), e.public_goal[k]) == goal_atoms.end())
            throw ImportError(at_line(manifest_file->name, e.atom_lines[k]) + ": public goal atom " + e.public_goal[k] +
                              " of '" + r.problem_id + "' is not a goal atom of " + file.name);
        r.public_goal.clear();
        for (const auto& g : goal_atoms) (known.count(g) ? r.public_goal : r.hidden_goal).push_back(g);
      }
    }
    if (manifest_file) r.attributes.push_back({"import.manifest", base_name(manifest_file->name)});
    out.problems.push_back(std::move(r));
  }
  for (const auto& [id, entry] : manifest)
    if (!id_source.count(id))
      throw ImportError(at_line(manifest_file->name, entry.line) + ": problem '" + id + "' is not among the imported problems");
  return out;
}

// ---- plans

bool is_plan_file_name(const std::string& file_name) {
  const std::string ext = std::filesystem::path(file_name).extension().string();
  return ext == ".plan" || ext == ".soln";
}

namespace {

struct PlanKey {
  std::size_t problem = 0;  // index into the problems
  std::string tag;          // "" for PROBLEM.plan
};

// Untagged first, then numeric tags by value, then other tags by name.
bool tag_less(const std::string& a, const std::string& b) {
  auto number = [](const std::string& t) -> std::optional<std::uint64_t> {
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || ec != std::errc() || end != t.data() + t.size()) return std::nullopt;
    return v;
  };
  if (a.empty() || b.empty()) return a.empty() && !b.empty();
  const auto na = number(a), nb = number(b);
  if (na && nb) return *na != *nb ? *na < *nb : a < b;
  if (na || nb) return na.has_value();
  return a < b;
}

}  // namespace

std::vector<formats::Plan> import_plans(const std::vector<formats::Problem>& problems,
                                        const std::vector<SourceFile>& plan_files) {
  std::map<std::string, std::size_t> index;
  for (std::size_t k = 0; k < problems.size(); ++k)
    if (!index.emplace(problems[k].problem_id, k).second)
      throw ImportError("problems input: problem_id '" + problems[k].problem_id + "' appears twice");
  struct Pending {
    PlanKey key;
    const SourceFile* file;
  };
  std::vector<Pending> pending;
  std::map<std::string, const SourceFile*> plan_ids;
  for (const SourceFile& file : plan_files) {
    const std::string name = base_name(file.name);
    if (!is_plan_file_name(name))
      throw ImportError(at_line(file.name, 1) + ": not a plan file name (expected PROBLEM.plan, PROBLEM.soln, "
                                                "PROBLEM.TAG.plan or PROBLEM.TAG.soln)");
    const std::string stem = std::filesystem::path(name).stem().string();
    // The longest problem_id that is the stem, or the stem up to a '.' before a tag.
    std::optional<PlanKey> key;
    if (auto it = index.find(stem); it != index.end()) key = PlanKey{it->second, ""};
    for (std::size_t dot = stem.rfind('.'); !key && dot != std::string::npos && dot > 0; dot = stem.rfind('.', dot - 1)) {
      if (auto it = index.find(stem.substr(0, dot)); it != index.end() && dot + 1 < stem.size())
        key = PlanKey{it->second, stem.substr(dot + 1)};
    }
    if (!key)
      throw ImportError(at_line(file.name, 1) + ": matches no problem of the problems input (a plan file is named "
                                                "PROBLEM.plan or PROBLEM.TAG.plan, PROBLEM a problem_id such as '" +
                        (problems.empty() ? std::string("p01") : problems.front().problem_id) + "')");
    const std::string plan_id = problems[key->problem].problem_id + "/import" + (key->tag.empty() ? "" : "." + key->tag);
    if (auto [it, fresh] = plan_ids.emplace(plan_id, &file); !fresh)
      throw ImportError(at_line(file.name, 1) + ": plan " + plan_id + " also comes from " + it->second->name);
    pending.push_back({*key, &file});
  }
  std::stable_sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) {
    if (a.key.problem != b.key.problem) return a.key.problem < b.key.problem;
    return tag_less(a.key.tag, b.key.tag);
  });
  std::vector<formats::Plan> plans;
  std::map<std::size_t, std::shared_ptr<const planner::Task>> tasks;
  for (const Pending& item : pending) {
    const formats::Problem& problem = problems[item.key.problem];
    auto& task = tasks[item.key.problem];
    if (!task) {
      try {
        task = std::make_shared<const planner::Task>(load_problem_task(problem));
      } catch (const std::runtime_error& e) {
        throw ImportError(item.file->name + ": " + e.what());
      }
    }
    planner::LocatedPlan located;
    try {
      located = planner::parse_located_plan_text(item.file->text, item.file->name);
    } catch (const std::runtime_error& e) {
      throw ImportError(e.what());
    }
    const planner::PlanValidation v = planner::validate_plan(*task, located.steps);
    if (!v.valid) {
      if (v.failing_step) {
        const std::size_t i = *v.failing_step;
        throw ImportError(at_line(item.file->name, located.step_lines[i]) + ": invalid plan for " + problem.problem_id +
                          ": step " + std::to_string(i + 1) + " " + v.failing_action + ": " + v.failed_precondition);
      }
      const std::size_t line = located.step_lines.empty() ? 1 : located.step_lines.back();
      throw ImportError(at_line(item.file->name, line) + ": invalid plan for " + problem.problem_id + ": " + v.reason);
    }
    if (located.cost && *located.cost != v.cost)
      throw ImportError(at_line(item.file->name, located.cost_line) + ": the file says cost " + std::to_string(*located.cost) +
                        ", but the plan costs " + std::to_string(v.cost) + " in " + problem.problem_id);
    formats::Plan plan;
    plan.plan_id = problem.problem_id + "/import" + (item.key.tag.empty() ? "" : "." + item.key.tag);
    plan.problem = problem;
    plan.planner = "import:" + base_name(item.file->name);
    plan.status = "solved";
    plan.actions = planner::operator_names(*task, v.operators);
    plan.cost = static_cast<double>(v.cost);
    plans.push_back(std::move(plan));
  }
  return plans;
}

}  // namespace explica::stages
