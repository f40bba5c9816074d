#include "planner/task.hpp"

#include <algorithm>
#include <cctype>

#include "formats/text_file.hpp"

namespace explica::planner {

std::string Task::normalize_name(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  bool pending_space = false;
  for (char raw : text) {
    char c = static_cast<char>(std::tolower(static_cast<unsigned char>(raw)));
    if (std::isspace(static_cast<unsigned char>(c))) {
      pending_space = !out.empty();
      continue;
    }
    if (pending_space && out.back() != '(' && c != ')') out.push_back(' ');
    pending_space = false;
    out.push_back(c);
  }
  return out;
}

std::optional<FactId> Task::find_fact(std::string_view atom) const {
  auto it = fact_index_.find(normalize_name(atom));
  if (it == fact_index_.end()) return std::nullopt;
  return it->second;
}

bool Task::is_static_fact(std::string_view atom) const { return static_index_.count(normalize_name(atom)) > 0; }

std::optional<OperatorId> Task::find_operator(std::string_view name) const {
  auto it = operator_index_.find(normalize_name(name));
  if (it == operator_index_.end()) return std::nullopt;
  return it->second;
}

Task Task::with_operator_order(const std::vector<OperatorId>& order) const {
  if (order.size() != operators_.size()) throw std::invalid_argument("operator order: not a permutation of the ids");
  std::vector<char> seen(operators_.size(), 0);
  Task t = *this;
  t.operators_.clear();
  t.operator_index_.clear();
  for (OperatorId o : order) {
    if (o < 0 || static_cast<std::size_t>(o) >= operators_.size() || seen[static_cast<std::size_t>(o)])
      throw std::invalid_argument("operator order: not a permutation of the ids");
    seen[static_cast<std::size_t>(o)] = 1;
    t.operator_index_.emplace(operators_[static_cast<std::size_t>(o)].name, static_cast<OperatorId>(t.operators_.size()));
    t.operators_.push_back(operators_[static_cast<std::size_t>(o)]);
  }
  return t;
}

State Task::initial_state() const {
  State s(num_facts());
  for (FactId f : init_) s.set(f);
  return s;
}

bool Task::applicable(OperatorId o, const State& s) const {
  const Operator& op = operators_[static_cast<std::size_t>(o)];
  for (FactId f : op.pre)
    if (!s.test(f)) return false;
  for (FactId f : op.pre_neg)
    if (s.test(f)) return false;
  return true;
}

void Task::apply_in_place(OperatorId o, State& s) const {
  const Operator& op = operators_[static_cast<std::size_t>(o)];
  for (FactId f : op.del) s.reset(f);
  for (FactId f : op.add) s.set(f);
}

State Task::successor(OperatorId o, const State& s) const {
  State next = s;
  apply_in_place(o, next);
  return next;
}

bool Task::satisfies(const State& s, const Goal& g) const {
  if (g.impossible) return false;
  for (FactId f : g.facts)
    if (!s.test(f)) return false;
  for (FactId f : g.negated)
    if (s.test(f)) return false;
  return true;
}

std::vector<std::string> Task::atoms(const State& s, bool with_static) const {
  std::vector<std::string> out;
  for (FactId f : s.facts()) out.push_back(fact_names_[static_cast<std::size_t>(f)]);
  if (with_static) out.insert(out.end(), static_facts_.begin(), static_facts_.end());
  return out;
}

Goal Task::make_goal(const std::vector<std::string>& positive, const std::vector<std::string>& negated_atoms) const {
  Goal g;
  for (const auto& a : positive) {
    if (auto f = find_fact(a)) {
      g.facts.push_back(*f);
    } else if (!is_static_fact(a)) {
      g.impossible = true;
      g.impossible_atoms.push_back(normalize_name(a));
    }
  }
  for (const auto& a : negated_atoms) {
    if (auto f = find_fact(a)) {
      g.negated.push_back(*f);
    } else if (is_static_fact(a)) {
      g.impossible = true;
      g.impossible_atoms.push_back("(not " + normalize_name(a) + ")");
    }
  }
  std::sort(g.facts.begin(), g.facts.end());
  g.facts.erase(std::unique(g.facts.begin(), g.facts.end()), g.facts.end());
  std::sort(g.negated.begin(), g.negated.end());
  g.negated.erase(std::unique(g.negated.begin(), g.negated.end()), g.negated.end());
  return g;
}

Task load_task(std::string_view domain_text, const std::string& domain_file, std::string_view problem_text,
               const std::string& problem_file, const GroundingLimits& limits) {
  Domain d = parse_domain(domain_text, domain_file);
  Problem p = parse_problem(problem_text, problem_file, d);
  return ground(d, p, limits);
}

Task load_task_files(const std::string& domain_path, const std::string& problem_path, const GroundingLimits& limits) {
  const std::string domain_text = formats::read_text_file(domain_path, "PDDL domain file");
  const std::string problem_text = formats::read_text_file(problem_path, "PDDL problem file");
  return load_task(domain_text, domain_path, problem_text, problem_path, limits);
}

}  // namespace explica::planner
