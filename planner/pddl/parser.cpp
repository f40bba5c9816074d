// PDDL domain and problem parser over located s-expressions.  Unsupported constructs are named
// in the error ("'forall' is not supported ..."), never silently skipped.
//
// Recursion: condition(), effect() and goal() recurse once per level of the s-expression, which
// the reader bounds (kMaxPddlNesting in sexpr.hpp), so no input can overflow the stack here.
//
// Repeated declarations, decided as Fast Downward does where the meaning is plain:
//   predicate, type, constant, function, action, object declared again identically
//       -> a warning with file:line:column (d.warnings / p.warnings), the repeat is ignored;
//   the same name declared again differently (other parameter types, parent type, type, arity,
//   action body) -> an error naming both places.
// "Identically" is: predicates the same parameter types (variable names do not matter), types
// the same parent, constants and objects the same type, functions the same arity, actions the
// same text up to case, spacing and comments.  An object that repeats a domain constant stays
// silent and takes the object's type, as before (IPC problems often list constants again).
#include <algorithm>
#include <charconv>
#include <set>

#include "planner/pddl/model.hpp"

namespace explica::planner {

const PredicateSignature* Domain::find_predicate(const std::string& predicate) const {
  for (const auto& p : predicates)
    if (p.name == predicate) return &p;
  return nullptr;
}

bool Domain::is_subtype(const std::string& type, const std::string& ancestor) const {
  if (ancestor == "object" || type == ancestor) return true;
  if (!ancestor.empty() && ancestor.front() == '(') {  // a union: any member will do
    for (const auto& m : type_members(ancestor))
      if (is_subtype(type, m)) return true;
    return false;
  }
  if (!type.empty() && type.front() == '(') {  // an object of (either a b) is an a and a b
    for (const auto& m : type_members(type))
      if (is_subtype(m, ancestor)) return true;
    return false;
  }
  // Up every parent; the hierarchy is acyclic (checked when the domain is read), `seen` only
  // saves walking a shared ancestor twice.
  std::vector<const std::string*> todo{&type};
  std::vector<const std::string*> seen;
  while (!todo.empty()) {
    const std::string* t = todo.back();
    todo.pop_back();
    if (*t == ancestor) return true;
    if (std::find_if(seen.begin(), seen.end(), [&](const std::string* s) { return *s == *t; }) != seen.end()) continue;
    seen.push_back(t);
    auto it = type_parents.find(*t);
    if (it == type_parents.end()) continue;
    for (const auto& parent : it->second) todo.push_back(&parent);
  }
  return false;
}

std::vector<std::string> type_members(const std::string& type) {
  if (type.empty() || type.front() != '(') return {type};
  // "(either a b)": the words after "either".
  std::vector<std::string> members;
  std::size_t pos = type.find(' ');
  while (pos != std::string::npos && pos + 1 < type.size()) {
    const std::size_t end = type.find_first_of(" )", pos + 1);
    members.push_back(type.substr(pos + 1, end - pos - 1));
    pos = type[end] == ' ' ? end : std::string::npos;
  }
  return members;
}

std::string either_type(std::vector<std::string> members) {
  std::sort(members.begin(), members.end());
  members.erase(std::unique(members.begin(), members.end()), members.end());
  if (std::find(members.begin(), members.end(), "object") != members.end()) return "object";  // the union is everything
  if (members.size() == 1) return members.front();
  std::string text = "(either";
  for (const auto& m : members) text += " " + m;
  return text + ")";
}

static bool same_tree(const SExpr& a, const SExpr& b) {
  if (a.is_list != b.is_list || a.atom != b.atom || a.items.size() != b.items.size()) return false;
  for (std::size_t k = 0; k < a.items.size(); ++k)
    if (!same_tree(a.items[k], b.items[k])) return false;  // bounded: kMaxPddlNesting
  return true;
}

std::string format_atom(const std::string& name, const std::vector<std::string>& args) {
  std::string s = "(" + name;
  for (const auto& a : args) s += " " + a;
  return s + ")";
}

namespace {

// Largest action cost or cost function value: costs are summed over plans and relaxed plans in
// int64, so a bound far below its range (Fast Downward's int) keeps every sum exact.
constexpr std::int64_t kMaxCost = 2147483647;

// Grounding matches an action's preconditions one recursion level per positive literal and per
// parameter, and orders the literals in time quadratic in their number: these bounds keep both
// small.  Real actions have fewer than 20 parameters and a few dozen precondition literals.
constexpr std::size_t kMaxActionParameters = 256;
constexpr std::size_t kMaxPreconditionLiterals = 4096;

const std::set<std::string, std::less<>> kSupportedRequirements = {
    ":strips", ":typing", ":negative-preconditions", ":equality", ":action-costs"};

// Constructs we know and reject with their name, so a user learns what to rewrite.
const std::set<std::string, std::less<>> kUnsupportedConnectives = {
    "or", "imply", "exists", "forall", "when", "decrease", "assign", "scale-up", "scale-down",
    "<", ">", "<=", ">=", "+", "-", "*", "/", "at", "over", "preference"};

class ParserBase {
 public:
  explicit ParserBase(const std::string& file) : file_(file) {}

 protected:
  SourceLocation at(const SExpr& e) const { return {file_, e.line, e.column}; }
  [[noreturn]] void fail(const SExpr& e, const std::string& message) const { throw PddlError(at(e), message); }
  void warn(std::vector<std::string>& out, const SExpr& e, const std::string& message) const {
    out.push_back(at(e).str() + ": warning: " + message);
  }
  // A name declared again: `first` is where it was declared before.
  void warn_repeat(std::vector<std::string>& out, const SExpr& e, const std::string& what, const SourceLocation& first) const {
    warn(out, e, what + " declared again, identically (first at " + first.str() + "); the repeat is ignored");
  }
  [[noreturn]] void fail_conflict(const SExpr& e, const std::string& what, const std::string& difference,
                                  const SourceLocation& first) const {
    fail(e, what + " declared again " + difference + " (first declared at " + first.str() + ")");
  }

  const SExpr& expect_list(const SExpr& e, const std::string& what) const {
    if (!e.is_list) fail(e, "expected " + what + ", found '" + e.atom + "'");
    return e;
  }
  const std::string& expect_name(const SExpr& e, const std::string& what) const {
    if (e.is_list) fail(e, "expected " + what + ", found a list");
    if (e.atom.empty() || e.atom[0] == '?' || e.atom[0] == ':') fail(e, "expected " + what + ", found '" + e.atom + "'");
    return e.atom;
  }

  [[noreturn]] void unsupported(const SExpr& e, std::string_view construct, std::string_view where) const {
    fail(e, "'" + std::string(construct) + "' is not supported in " + std::string(where) +
                " (explica supports :strips :typing :negative-preconditions :equality :action-costs)");
  }

  // `a b - t c` -> [(a,t),(b,t),(c,object)].  `on_type` resolves (and checks) each type name.
  // `where`, when given, receives the s-expression of each name (for duplicate messages).
  template <class ResolveType>
  std::vector<TypedName> typed_list(const SExpr& list, std::size_t first, bool variables, ResolveType&& on_type,
                                    std::vector<const SExpr*>* where = nullptr) const {
    std::vector<TypedName> out;
    std::size_t pending_from = 0;
    for (std::size_t i = first; i < list.items.size(); ++i) {
      const SExpr& item = list.items[i];
      if (item.is_atom("-")) {
        if (i + 1 >= list.items.size()) fail(item, "expected a type name after '-'");
        const SExpr& type = list.items[i + 1];
        std::string resolved;
        if (type.is_list) {
          // (either t1 t2 ...): the union of its members, as a canonical type string (model.hpp).
          if (type.head() != "either") fail(type, "expected a type name or (either TYPE...) after '-'");
          if (type.items.size() < 2) fail(type, "(either) names no type");
          if (pending_from == out.size()) fail(item, "'-' (either ...) has no names before it");
          std::vector<std::string> members;
          for (std::size_t m = 1; m < type.items.size(); ++m) {
            if (type.items[m].is_list) fail(type.items[m], "expected a type name in (either ...), found a list");
            members.push_back(on_type(type.items[m]));
          }
          resolved = either_type(std::move(members));
        } else {
          if (pending_from == out.size()) fail(item, "'-' " + type.atom + " has no names before it");
          resolved = on_type(type);
        }
        for (std::size_t k = pending_from; k < out.size(); ++k) out[k].type = resolved;
        pending_from = out.size();
        ++i;
        continue;
      }
      if (item.is_list) fail(item, std::string("expected a ") + (variables ? "variable" : "name") + ", found a list");
      if (variables && item.atom[0] != '?') fail(item, "expected a variable (?name), found '" + item.atom + "'");
      if (!variables && (item.atom[0] == '?' || item.atom[0] == ':'))
        fail(item, "expected a name, found '" + item.atom + "'");
      out.push_back({item.atom, "object"});
      if (where) where->push_back(&item);
    }
    return out;
  }

  const std::string& file_;
};

class DomainParser : ParserBase {
 public:
  using ParserBase::ParserBase;

  Domain parse(const SExpr& root) {
    d_.file = file_;
    if (root.head() != "define") fail(root, "expected (define (domain NAME) ...)");
    if (root.items.size() < 2 || root.items[1].head() != "domain" || root.items[1].items.size() != 2)
      fail(root.items.size() < 2 ? root : root.items[1], "expected (domain NAME) after define");
    d_.name = expect_name(root.items[1].items[1], "a domain name");
    d_.type_parents["object"] = {};
    // Sections may come in any order in real files, but types must be known before use: read them first.
    for (std::size_t i = 2; i < root.items.size(); ++i)
      if (root.items[i].head() == ":types") parse_types(root.items[i]);
    for (std::size_t i = 2; i < root.items.size(); ++i) {
      const SExpr& section = expect_list(root.items[i], "a domain section such as (:predicates ...)");
      std::string_view key = section.head();
      if (key == ":requirements") parse_requirements(section);
      else if (key == ":types") continue;
      else if (key == ":constants") parse_constants(section);
      else if (key == ":predicates") parse_predicates(section);
      else if (key == ":functions") parse_functions(section);
      else if (key == ":action") parse_action(section);
      else if (key == ":derived" || key == ":durative-action" || key == ":axiom")
        unsupported(section, key, "domains");
      else fail(section, "unknown domain section '" + std::string(key) + "'");
    }
    check_type_cycles();
    return std::move(d_);
  }

 private:
  void parse_requirements(const SExpr& s) {
    for (std::size_t i = 1; i < s.items.size(); ++i) {
      const std::string& r = expect_name_or_key(s.items[i]);
      d_.requirements.push_back(r);
      if (!kSupportedRequirements.count(r))
        warn(d_.warnings, s.items[i], "requirement " + r + " is not supported; constructs that need it will be rejected");
    }
  }
  const std::string& expect_name_or_key(const SExpr& e) const {
    if (e.is_list) fail(e, "expected a requirement such as :strips, found a list");
    return e.atom;
  }

  // A type listed again with another parent (`a - b a - c`, or `a - (either b c)`) has all of
  // them, as Fast Downward reads it; listed again with the parents it has, a warning.
  void parse_types(const SExpr& s) {
    d_.has_types_section = true;
    std::vector<const SExpr*> where;
    auto types = typed_list(
        s, 1, false,
        [&](const SExpr& t) {
          if (!d_.type_parents.count(t.atom)) d_.type_parents[t.atom] = {"object"};
          return t.atom;
        },
        &where);
    for (std::size_t k = 0; k < types.size(); ++k) {
      const auto& t = types[k];
      if (t.name == "object") continue;
      std::vector<std::string> parents = type_members(t.type);
      auto& current = d_.type_parents[t.name];
      // A type named only as a parent ("- vehicle") is not declared yet; its own entry may follow.
      if (auto it = declared_types_.find(t.name); it != declared_types_.end()) {
        bool known = true;
        for (const auto& p : parents)
          known = known && (p == "object" || std::find(current.begin(), current.end(), p) != current.end());
        if (known) {
          warn_repeat(d_.warnings, *where[k], "type '" + t.name + "'", it->second);
          continue;
        }
        parents.insert(parents.end(), current.begin(), current.end());
      } else {
        declared_types_.emplace(t.name, at(*where[k]));
      }
      std::sort(parents.begin(), parents.end());
      parents.erase(std::unique(parents.begin(), parents.end()), parents.end());
      if (parents.size() > 1) parents.erase(std::remove(parents.begin(), parents.end(), "object"), parents.end());
      current = std::move(parents);
    }
  }

  // `a - b  b - a` would leave every subtype test walking in a circle; name it instead.  Depth
  // first over the parents, iteratively (a hierarchy may be a long chain).
  void check_type_cycles() const {
    std::map<std::string, int> state;  // 1 on the current path, 2 done
    for (const auto& [name, location] : declared_types_) {
      if (state[name] == 2) continue;
      std::vector<std::pair<const std::string*, std::size_t>> path{{&name, 0}};
      state[name] = 1;
      while (!path.empty()) {
        auto& [type, next] = path.back();
        const auto it = d_.type_parents.find(*type);
        if (it == d_.type_parents.end() || next >= it->second.size()) {
          state[*type] = 2;
          path.pop_back();
          continue;
        }
        const std::string& parent = it->second[next++];
        if (state[parent] == 1) {
          const auto w = declared_types_.find(parent);
          throw PddlError(w != declared_types_.end() ? w->second : location,
                          "type '" + parent + "' is its own ancestor (the :types hierarchy has a cycle)");
        }
        if (state[parent] == 0) {
          state[parent] = 1;
          path.emplace_back(&parent, 0);
        }
      }
    }
  }

  std::string resolve_type(const SExpr& t) {
    if (d_.type_parents.count(t.atom)) return t.atom;
    if (!d_.has_types_section) {
      warn(d_.warnings, t, "type '" + t.atom + "' used but the domain has no :types section; treated as object");
      return "object";
    }
    fail(t, "undefined type '" + t.atom + "' (not declared in :types)");
  }

  void parse_constants(const SExpr& s) {
    std::vector<const SExpr*> where;
    auto cs = typed_list(s, 1, false, [&](const SExpr& t) { return resolve_type(t); }, &where);
    for (std::size_t k = 0; k < cs.size(); ++k) {
      if (auto it = constant_where_.find(cs[k].name); it != constant_where_.end()) {
        const auto existing = d_.constants.begin() + static_cast<long>(constant_position_.at(cs[k].name));
        if (existing->type == cs[k].type) {
          warn_repeat(d_.warnings, *where[k], "constant '" + cs[k].name + "'", it->second);
          continue;
        }
        fail_conflict(*where[k], "constant '" + cs[k].name + "'",
                      "with type '" + cs[k].type + "' (was '" + existing->type + "')", it->second);
      }
      constant_where_.emplace(cs[k].name, at(*where[k]));
      constant_position_.emplace(cs[k].name, d_.constants.size());
      d_.constants.push_back(cs[k]);
    }
  }

  void parse_predicates(const SExpr& s) {
    for (std::size_t i = 1; i < s.items.size(); ++i) {
      const SExpr& p = expect_list(s.items[i], "a predicate declaration (name ?x ...)");
      if (p.items.empty()) fail(p, "empty predicate declaration");
      PredicateSignature sig;
      sig.name = expect_name(p.items[0], "a predicate name");
      for (auto& v : typed_list(p, 1, true, [&](const SExpr& t) { return resolve_type(t); }))
        sig.parameter_types.push_back(v.type);
      if (const PredicateSignature* earlier = find_predicate(sig.name)) {
        const SourceLocation& first = predicate_where_.at(sig.name);
        if (earlier->parameter_types == sig.parameter_types) {
          warn_repeat(d_.warnings, p, "predicate '" + sig.name + "'", first);
          continue;
        }
        fail_conflict(p, "predicate '" + sig.name + "'",
                      "with parameters " + signature_text(sig) + " (was " + signature_text(*earlier) + ")", first);
      }
      predicate_where_.emplace(sig.name, at(p));
      predicate_index_.emplace(sig.name, d_.predicates.size());
      d_.predicates.push_back(std::move(sig));
    }
  }

  static std::string signature_text(const PredicateSignature& sig) {
    std::string text = "(";
    for (std::size_t k = 0; k < sig.parameter_types.size(); ++k) text += (k ? " " : "") + sig.parameter_types[k];
    return text + ")";
  }

  void parse_functions(const SExpr& s) {
    for (std::size_t i = 1; i < s.items.size(); ++i) {
      const SExpr& f = s.items[i];
      if (f.is_atom("-")) {
        if (i + 1 >= s.items.size() || !s.items[i + 1].is_atom("number"))
          fail(f, "only numeric functions (- number) are supported");
        ++i;
        continue;
      }
      expect_list(f, "a function declaration (name ?x ...)");
      if (f.items.empty()) fail(f, "empty function declaration");
      std::string name = expect_name(f.items[0], "a function name");
      auto params = typed_list(f, 1, true, [&](const SExpr& t) { return resolve_type(t); });
      const int arity = static_cast<int>(params.size());
      if (auto it = d_.function_arity.find(name); it != d_.function_arity.end()) {
        const SourceLocation& first = function_where_.at(name);
        if (it->second == arity) {
          warn_repeat(d_.warnings, f, "function '" + name + "'", first);
          continue;
        }
        fail_conflict(f, "function '" + name + "'",
                      "with arity " + std::to_string(arity) + " (was " + std::to_string(it->second) + ")", first);
      }
      function_where_.emplace(name, at(f));
      d_.function_arity[name] = arity;
    }
  }

  Term term(const SExpr& e, const ActionSchema& a) const {
    if (e.is_list) fail(e, "expected a variable or constant, found a list");
    Term t;
    if (e.atom[0] == '?') {
      for (std::size_t k = 0; k < a.parameters.size(); ++k)
        if (a.parameters[k].name == e.atom) t.parameter = static_cast<int>(k);
      if (t.parameter < 0) fail(e, "undefined variable '" + e.atom + "' (not a parameter of action '" + a.name + "')");
      return t;
    }
    const bool known = constant_where_.count(e.atom) > 0;
    if (!known) fail(e, "undefined constant '" + e.atom + "' in action '" + a.name + "' (not declared in :constants)");
    t.constant = e.atom;
    return t;
  }

  Atom atom(const SExpr& e, const ActionSchema& a, std::string_view where) const {
    expect_list(e, "an atom (predicate args...)");
    if (e.items.empty()) fail(e, "empty atom");
    if (e.items[0].is_list) fail(e, "expected a predicate name");
    const std::string& name = e.items[0].atom;
    if (!find_predicate(name) && kUnsupportedConnectives.count(name)) unsupported(e, name, where);
    Atom out;
    out.predicate = name;
    out.where = at(e);
    std::size_t arity = e.items.size() - 1;
    if (name == "=") {
      if (arity != 2) fail(e, "equality '=' takes 2 arguments, found " + std::to_string(arity));
    } else {
      const PredicateSignature* sig = find_predicate(name);
      if (!sig) {
        if (d_.function_arity.count(name)) unsupported(e, "numeric fluent '" + name + "'", where);
        fail(e, "undefined predicate '" + name + "'");
      }
      if (sig->parameter_types.size() != arity)
        fail(e, "predicate '" + name + "' has arity " + std::to_string(sig->parameter_types.size()) + ", used with " +
                    std::to_string(arity) + " argument" + (arity == 1 ? "" : "s"));
    }
    for (std::size_t k = 1; k < e.items.size(); ++k) out.args.push_back(term(e.items[k], a));
    return out;
  }

  void condition(const SExpr& e, ActionSchema& a, std::vector<Literal>& out) const {
    expect_list(e, "a condition");
    if (e.items.empty()) return;  // () is the empty precondition
    std::string_view h = e.head();
    if (h == "and") {
      for (std::size_t k = 1; k < e.items.size(); ++k) condition(e.items[k], a, out);
    } else if (h == "not") {
      if (e.items.size() != 2) fail(e, "'not' takes exactly one atom");
      const SExpr& inner = e.items[1];
      std::string inner_head(inner.head());
      if (inner.is_list && (inner_head == "and" || inner_head == "not" ||
                            (!find_predicate(inner_head) && kUnsupportedConnectives.count(inner_head))))
        unsupported(inner, "not (" + std::string(inner.head()) + " ...)", "preconditions");
      out.push_back({atom(inner, a, "preconditions"), true});
    } else {
      out.push_back({atom(e, a, "preconditions"), false});
    }
  }

  void effect(const SExpr& e, ActionSchema& a) const {
    expect_list(e, "an effect");
    if (e.items.empty()) return;
    std::string_view h = e.head();
    if (h == "and") {
      for (std::size_t k = 1; k < e.items.size(); ++k) effect(e.items[k], a);
    } else if (h == "not") {
      if (e.items.size() != 2) fail(e, "'not' takes exactly one atom");
      Atom x = atom(e.items[1], a, "effects");
      if (x.predicate == "=") fail(e, "equality cannot be an effect");
      a.delete_effects.push_back(std::move(x));
    } else if (h == "increase") {
      cost_effect(e, a);
    } else {
      Atom x = atom(e, a, "effects");
      if (x.predicate == "=") fail(e, "equality cannot be an effect");
      a.add_effects.push_back(std::move(x));
    }
  }

  void cost_effect(const SExpr& e, ActionSchema& a) const {
    if (e.items.size() != 3) fail(e, "expected (increase (total-cost) VALUE)");
    const SExpr& target = e.items[1];
    if (!(target.is_list && target.items.size() == 1 && target.items[0].is_atom("total-cost")))
      unsupported(target, "increase of a numeric fluent other than (total-cost)", "effects");
    if (a.cost.present) fail(e, "action '" + a.name + "' increases total-cost twice");
    a.cost.present = true;
    const SExpr& value = e.items[2];
    if (!value.is_list) {
      a.cost.constant = parse_cost_number(value);
      return;
    }
    if (value.items.empty() || value.items[0].is_list) fail(value, "expected a cost function term (f args...)");
    const std::string& f = value.items[0].atom;
    if (kUnsupportedConnectives.count(f)) unsupported(value, "arithmetic '" + f + "'", "cost expressions");
    auto it = d_.function_arity.find(f);
    if (it == d_.function_arity.end()) fail(value, "undefined function '" + f + "' (not declared in :functions)");
    if (static_cast<std::size_t>(it->second) != value.items.size() - 1)
      fail(value, "function '" + f + "' has arity " + std::to_string(it->second) + ", used with " +
                      std::to_string(value.items.size() - 1));
    Atom fa;
    fa.predicate = f;
    fa.where = at(value);
    for (std::size_t k = 1; k < value.items.size(); ++k) fa.args.push_back(term(value.items[k], a));
    a.cost.function = std::move(fa);
  }

  std::int64_t parse_cost_number(const SExpr& v) const {
    std::string s = v.atom;
    if (auto dot = s.find('.'); dot != std::string::npos && s.find_first_not_of('0', dot + 1) == std::string::npos)
      s.resize(dot);
    std::int64_t n = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), n);
    if (ec != std::errc() || p != s.data() + s.size() || n < 0 || n > kMaxCost)
      fail(v, "expected a non-negative integer action cost up to " + std::to_string(kMaxCost) + ", found '" + v.atom + "'");
    return n;
  }

  void parse_action(const SExpr& s) {
    ActionSchema a;
    a.where = at(s);
    if (s.items.size() < 2) fail(s, "expected an action name after :action");
    a.name = expect_name(s.items[1], "an action name");
    if (auto it = action_tree_.find(a.name); it != action_tree_.end()) {
      if (same_tree(*it->second, s)) {
        warn_repeat(d_.warnings, s.items[1], "action '" + a.name + "'", at(*it->second));
        return;
      }
      fail_conflict(s.items[1], "action '" + a.name + "'", "with a different definition", at(*it->second));
    }
    action_tree_.emplace(a.name, &s);
    for (std::size_t i = 2; i < s.items.size(); ++i) {
      const SExpr& key = s.items[i];
      if (key.is_list) fail(key, "expected :parameters, :precondition or :effect");
      if (i + 1 >= s.items.size()) fail(key, "expected a value after " + key.atom);
      const SExpr& value = s.items[++i];
      if (key.atom == ":parameters") {
        expect_list(value, "a parameter list");
        std::vector<const SExpr*> where;
        a.parameters = typed_list(value, 0, true, [&](const SExpr& t) { return resolve_type(t); }, &where);
        if (a.parameters.size() > kMaxActionParameters)
          fail(value, "action '" + a.name + "' has " + std::to_string(a.parameters.size()) + " parameters, more than the " +
                          std::to_string(kMaxActionParameters) + " explica grounds");
        for (std::size_t k = 0; k < a.parameters.size(); ++k)  // quadratic, but in at most kMaxActionParameters
          for (std::size_t j = 0; j < k; ++j)
            if (a.parameters[j].name == a.parameters[k].name)
              fail(*where[k], "parameter '" + a.parameters[k].name + "' of action '" + a.name + "' declared twice");
      } else if (key.atom == ":precondition") {
        condition(value, a, a.precondition);
        if (a.precondition.size() > kMaxPreconditionLiterals)
          fail(value, "action '" + a.name + "' has " + std::to_string(a.precondition.size()) +
                          " precondition literals, more than the " + std::to_string(kMaxPreconditionLiterals) +
                          " explica grounds");
      } else if (key.atom == ":effect") {
        effect(value, a);
      } else {
        fail(key, "unknown action keyword '" + key.atom + "' (expected :parameters, :precondition or :effect)");
      }
    }
    d_.actions.push_back(std::move(a));
  }

  // Lookups by name in logarithmic time: a file may declare a million predicates or constants.
  const PredicateSignature* find_predicate(const std::string& name) const {
    auto it = predicate_index_.find(name);
    return it == predicate_index_.end() ? nullptr : &d_.predicates[it->second];
  }

  Domain d_;
  std::map<std::string, std::size_t> predicate_index_, constant_position_;  // into d_.predicates, d_.constants
  // Where each name was first declared, for the messages about repeats.
  std::map<std::string, SourceLocation> declared_types_, constant_where_, predicate_where_, function_where_;
  std::map<std::string, const SExpr*> action_tree_;  // into the root being parsed
};

class ProblemParser : ParserBase {
 public:
  ProblemParser(const std::string& file, const Domain& domain) : ParserBase(file), d_(domain) {
    for (const auto& p : d_.predicates) predicates_.emplace(p.name, &p);
  }

  Problem parse(const SExpr& root) {
    p_.file = file_;
    if (root.head() != "define") fail(root, "expected (define (problem NAME) ...)");
    if (root.items.size() < 2 || root.items[1].head() != "problem" || root.items[1].items.size() != 2)
      fail(root.items.size() < 2 ? root : root.items[1], "expected (problem NAME) after define");
    p_.name = expect_name(root.items[1].items[1], "a problem name");
    p_.name_where = at(root.items[1].items[1]);
    for (const auto& c : d_.constants) declare(c, nullptr);
    // Objects first: init and goal may precede :objects in sloppy files.
    for (std::size_t i = 2; i < root.items.size(); ++i)
      if (root.items[i].head() == ":objects") parse_objects(root.items[i]);
    bool has_goal = false;
    for (std::size_t i = 2; i < root.items.size(); ++i) {
      const SExpr& section = expect_list(root.items[i], "a problem section such as (:init ...)");
      std::string_view key = section.head();
      if (key == ":domain") {
        if (section.items.size() != 2) fail(section, "expected (:domain NAME)");
        p_.domain_name = expect_name(section.items[1], "a domain name");
        p_.domain_where = at(section.items[1]);
        if (p_.domain_name != d_.name)
          warn(p_.warnings, section.items[1], "problem names domain '" + p_.domain_name + "' but the domain is '" + d_.name + "'");
      } else if (key == ":objects") {
        continue;
      } else if (key == ":requirements") {
        continue;
      } else if (key == ":init") {
        parse_init(section);
      } else if (key == ":goal") {
        if (section.items.size() != 2) fail(section, "expected (:goal CONDITION)");
        goal(section.items[1]);
        has_goal = true;
      } else if (key == ":metric") {
        parse_metric(section);
      } else if (key == ":constraints") {
        unsupported(section, ":constraints", "problems");
      } else {
        fail(section, "unknown problem section '" + std::string(key) + "'");
      }
    }
    if (!has_goal) fail(root, "problem '" + p_.name + "' has no (:goal ...)");
    return std::move(p_);
  }

 private:
  // `e` is the object's name in :objects, or null for a domain constant.
  void declare(const TypedName& o, const SExpr* e) {
    auto [it, inserted] = object_types_.emplace(o.name, o.type);
    if (e) {
      if (auto seen = object_where_.find(o.name); seen != object_where_.end()) {
        if (it->second == o.type) {
          warn_repeat(p_.warnings, *e, "object '" + o.name + "'", seen->second);
          return;
        }
        fail_conflict(*e, "object '" + o.name + "'", "with type '" + o.type + "' (was '" + it->second + "')", seen->second);
      }
      object_where_.emplace(o.name, at(*e));
    }
    if (inserted) {
      object_position_.emplace(o.name, p_.objects.size());
      p_.objects.push_back(o);
      return;
    }
    // An object repeating a constant keeps the later, more specific type.
    it->second = o.type;
    p_.objects[object_position_.at(o.name)].type = o.type;
  }

  void parse_objects(const SExpr& s) {
    std::vector<const SExpr*> where;
    auto objs = typed_list(s, 1, false, [&](const SExpr& t) -> std::string {
      if (d_.type_parents.count(t.atom)) return t.atom;
      if (!d_.has_types_section) {
        warn(p_.warnings, t, "type '" + t.atom + "' but the domain has no :types section; treated as object");
        return "object";
      }
      fail(t, "undefined type '" + t.atom + "' (not declared in the domain's :types)");
    }, &where);
    for (std::size_t k = 0; k < objs.size(); ++k) declare(objs[k], where[k]);
  }

  GroundAtom ground_atom(const SExpr& e, std::string_view where) const {
    expect_list(e, "an atom (predicate objects...)");
    if (e.items.empty()) fail(e, "empty atom");
    if (e.items[0].is_list) fail(e, "expected a predicate name");
    GroundAtom a;
    a.predicate = e.items[0].atom;
    a.where = at(e);
    if (!find_predicate(a.predicate) && kUnsupportedConnectives.count(a.predicate)) unsupported(e, a.predicate, where);
    std::size_t arity = e.items.size() - 1;
    if (a.predicate == "=") {
      if (arity != 2) fail(e, "equality '=' takes 2 arguments");
    } else {
      const PredicateSignature* sig = find_predicate(a.predicate);
      if (!sig) fail(e, "undefined predicate '" + a.predicate + "'");
      if (sig->parameter_types.size() != arity)
        fail(e, "predicate '" + a.predicate + "' has arity " + std::to_string(sig->parameter_types.size()) +
                    ", used with " + std::to_string(arity) + " argument" + (arity == 1 ? "" : "s"));
    }
    for (std::size_t k = 1; k < e.items.size(); ++k) a.args.push_back(object(e.items[k]));
    return a;
  }

  std::string object(const SExpr& e) const {
    if (e.is_list) fail(e, "expected an object name, found a list");
    if (e.atom[0] == '?') fail(e, "variable '" + e.atom + "' in a ground atom");
    if (!object_types_.count(e.atom)) fail(e, "undefined object '" + e.atom + "' (not in :objects or :constants)");
    return e.atom;
  }

  void parse_init(const SExpr& s) {
    for (std::size_t i = 1; i < s.items.size(); ++i) {
      const SExpr& e = expect_list(s.items[i], "an initial atom");
      if (e.head() == "=") {
        if (e.items.size() != 3 || !e.items[1].is_list || e.items[1].items.empty())
          fail(e, "expected (= (function args...) NUMBER)");
        const SExpr& f = e.items[1];
        std::string name = expect_name(f.items[0], "a function name");
        auto it = d_.function_arity.find(name);
        if (it == d_.function_arity.end()) fail(f, "undefined function '" + name + "'");
        if (static_cast<std::size_t>(it->second) != f.items.size() - 1)
          fail(f, "function '" + name + "' has arity " + std::to_string(it->second) + ", used with " +
                      std::to_string(f.items.size() - 1));
        std::vector<std::string> args;
        for (std::size_t k = 1; k < f.items.size(); ++k) args.push_back(object(f.items[k]));
        const SExpr& v = e.items[2];
        if (v.is_list) fail(v, "expected a number");
        std::string text = v.atom;
        if (auto dot = text.find('.'); dot != std::string::npos && text.find_first_not_of('0', dot + 1) == std::string::npos)
          text.resize(dot);
        std::int64_t n = 0;
        auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
        if (ec != std::errc() || p != text.data() + text.size() || n < 0 || n > kMaxCost)
          fail(v, "expected a non-negative integer value up to " + std::to_string(kMaxCost) + ", found '" + v.atom + "'");
        // The same value twice is harmless; two different values leave the cost undefined.
        auto [value, inserted] = p_.function_values.emplace(format_atom(name, args), n);
        if (!inserted && value->second != n)
          fail(e, "function value " + value->first + " given twice, as " + std::to_string(value->second) + " and " +
                      std::to_string(n));
        continue;
      }
      if (e.head() == "not") continue;  // closed world: a negative initial literal says nothing new
      p_.init.push_back(ground_atom(e, "the initial state"));
    }
  }

  void goal(const SExpr& e) {
    expect_list(e, "a goal condition");
    if (e.items.empty()) return;
    std::string_view h = e.head();
    if (h == "and") {
      for (std::size_t k = 1; k < e.items.size(); ++k) goal(e.items[k]);
    } else if (h == "not") {
      if (e.items.size() != 2) fail(e, "'not' takes exactly one atom");
      p_.goal.push_back({ground_atom(e.items[1], "goals"), true});
    } else {
      p_.goal.push_back({ground_atom(e, "goals"), false});
    }
  }

  void parse_metric(const SExpr& s) {
    if (s.items.size() == 3 && s.items[1].is_atom("minimize") && s.items[2].is_list && s.items[2].items.size() == 1 &&
        s.items[2].items[0].is_atom("total-cost")) {
      p_.minimize_total_cost = true;
      return;
    }
    unsupported(s, "a metric other than (minimize (total-cost))", "problems");
  }

  const Domain& d_;
  Problem p_;
  std::map<std::string, std::string> object_types_;
  std::map<std::string, SourceLocation> object_where_;  // objects of :objects, where first listed
  std::map<std::string, std::size_t> object_position_;  // into p_.objects
  std::map<std::string, const PredicateSignature*, std::less<>> predicates_;

  const PredicateSignature* find_predicate(const std::string& name) const {
    auto it = predicates_.find(name);
    return it == predicates_.end() ? nullptr : it->second;
  }
};

}  // namespace

Domain parse_domain(std::string_view text, const std::string& file) {
  return DomainParser(file).parse(parse_sexpr(text, file));
}

Problem parse_problem(std::string_view text, const std::string& file, const Domain& domain) {
  return ProblemParser(file, domain).parse(parse_sexpr(text, file));
}

}  // namespace explica::planner
