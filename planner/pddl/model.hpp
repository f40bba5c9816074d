#pragma once
// The lifted PDDL model: what the parser produces and grounding consumes.  All names are lower case.
// Supported: :strips :typing :negative-preconditions :equality :action-costs (total-cost increased
// by a constant or by a static cost function), constants, conjunctive preconditions and goals of
// literals, conjunctive effects of literals.
//
// Types as IPC domains write them, read as Fast Downward reads them:
//   - a type may have several parents: `(:types a - b a - c)` or `(:types a - (either b c))`;
//     an object of type a is then a b and a c (and everything above them);
//   - `(either t1 t2 ...)` as the type of a parameter, a predicate argument, an object or a
//     constant.  A type is a string: a declared name, or the canonical text "(either t1 t2)"
//     (members resolved, sorted, without repeats; one member is just that name).  A parameter
//     of an either type ranges over the union of its members; an object (or constant) declared
//     of an either type belongs to every member, as a type with those parents would.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "planner/pddl/sexpr.hpp"

namespace explica::planner {

// An argument of an atom in an action: a parameter (index into the action's parameters) or a constant.
struct Term {
  int parameter = -1;    // >= 0: the action parameter with this index
  std::string constant;  // when parameter < 0: an object or constant name
};

struct Atom {
  std::string predicate;  // "=" for equality
  std::vector<Term> args;
  SourceLocation where;
};

struct Literal {
  Atom atom;
  bool negated = false;
};

struct TypedName {
  std::string name;
  std::string type = "object";
};

// Cost of an action: `(increase (total-cost) N)` or `(increase (total-cost) (f args))`.
struct CostExpression {
  bool present = false;
  std::int64_t constant = 0;
  std::optional<Atom> function;  // static cost function term, looked up in the problem's init
};

struct ActionSchema {
  std::string name;
  std::vector<TypedName> parameters;
  std::vector<Literal> precondition;
  std::vector<Atom> add_effects;
  std::vector<Atom> delete_effects;
  CostExpression cost;
  SourceLocation where;
};

struct PredicateSignature {
  std::string name;
  std::vector<std::string> parameter_types;
};

struct Domain {
  std::string name;
  std::string file;
  std::vector<std::string> requirements;
  bool has_types_section = false;
  // Every declared type -> its parents, sorted, no repeats ("object" -> none; a type declared without
  // a parent -> {"object"}).  Several parents: a type listed twice, or `- (either b c)` in :types.
  std::map<std::string, std::vector<std::string>> type_parents;
  std::vector<TypedName> constants;
  std::vector<PredicateSignature> predicates;  // declaration order (facts are sorted by it)
  std::map<std::string, int> function_arity;   // total-cost and static cost functions
  std::vector<ActionSchema> actions;
  std::vector<std::string> warnings;  // "file:line:column: text", e.g. an undeclared type treated as object

  const PredicateSignature* find_predicate(const std::string& name) const;
  // Whether an object of `type` is an `ancestor`: either types on either side as model.hpp says
  // (ancestor "(either a b)": a or b; type "(either a b)": a member is an ancestor).
  bool is_subtype(const std::string& type, const std::string& ancestor) const;
};

// The members of a type string: {"a", "b"} for "(either a b)", {"t"} for "t".
std::vector<std::string> type_members(const std::string& type);
// The canonical type string of a union of member types (sorted, without repeats).
std::string either_type(std::vector<std::string> members);

struct GroundAtom {
  std::string predicate;
  std::vector<std::string> args;
  SourceLocation where;
};

struct GroundLiteral {
  GroundAtom atom;
  bool negated = false;
};

struct Problem {
  std::string name;
  std::string domain_name;               // of (:domain NAME); empty when the file has none
  std::string file;
  SourceLocation name_where, domain_where;  // of NAME in (problem NAME) and in (:domain NAME)
  std::vector<TypedName> objects;
  std::vector<GroundAtom> init;
  std::map<std::string, std::int64_t> function_values;  // "(travel-slow f0 f1)" -> 6
  std::vector<GroundLiteral> goal;
  bool minimize_total_cost = false;  // (:metric minimize (total-cost))
  std::vector<std::string> warnings;
};

// Parses a domain; throws PddlError with file:line:column on any error or unsupported construct.
Domain parse_domain(std::string_view text, const std::string& file);
// Parses a problem against its domain (objects, predicates and arities are checked).
Problem parse_problem(std::string_view text, const std::string& file, const Domain& domain);

// The printed form of a ground atom or operator: "(name arg1 arg2)".
std::string format_atom(const std::string& name, const std::vector<std::string>& args);

}  // namespace explica::planner
