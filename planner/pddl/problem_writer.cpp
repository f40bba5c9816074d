#include "planner/pddl/problem_writer.hpp"

#include <sstream>

namespace explica::planner {
namespace {

const std::string& renamed(const std::string& name, const std::map<std::string, std::string>& rename) {
  const auto it = rename.find(name);
  return it == rename.end() ? name : it->second;
}

std::string atom_text(const GroundAtom& atom, const std::map<std::string, std::string>& rename) {
  std::vector<std::string> args;
  for (const auto& a : atom.args) args.push_back(renamed(a, rename));
  return format_atom(atom.predicate, args);
}

}  // namespace

std::string rename_atom_text(const std::string& atom, const std::map<std::string, std::string>& rename) {
  std::string inner = atom;
  if (inner.size() >= 2 && inner.front() == '(' && inner.back() == ')') inner = inner.substr(1, inner.size() - 2);
  std::istringstream words(inner);
  std::string head, word;
  words >> head;
  std::vector<std::string> args;
  while (words >> word) args.push_back(renamed(word, rename));
  return format_atom(head, args);
}

std::string write_problem(const Problem& problem, const std::map<std::string, std::string>& rename) {
  std::ostringstream out;
  out << "(define (problem " << problem.name << ")\n  (:domain " << problem.domain_name << ")\n  (:objects";
  for (const auto& o : problem.objects) out << "\n    " << renamed(o.name, rename) << " - " << o.type;
  out << ")\n  (:init";
  for (const auto& atom : problem.init) out << "\n    " << atom_text(atom, rename);
  for (const auto& [function, value] : problem.function_values)
    out << "\n    (= " << rename_atom_text(function, rename) << " " << value << ")";
  out << ")\n  (:goal (and";
  for (const auto& literal : problem.goal) {
    const std::string text = atom_text(literal.atom, rename);
    out << "\n    " << (literal.negated ? "(not " + text + ")" : text);
  }
  out << "))";
  if (problem.minimize_total_cost) out << "\n  (:metric minimize (total-cost))";
  out << ")\n";
  return out.str();
}

}  // namespace explica::planner
