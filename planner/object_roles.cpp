// Object roles from argument positions (object_roles.hpp has the rules).
#include "planner/object_roles.hpp"

#include <algorithm>
#include <numeric>
#include <set>

namespace explica::planner {
namespace {

using Slot = std::pair<std::string, std::size_t>;  // (predicate, 0-based argument position)

class SlotClasses {
 public:
  std::size_t id(const Slot& s) {
    const auto [it, added] = ids_.emplace(s, parent_.size());
    if (added) parent_.push_back(parent_.size());
    return it->second;
  }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);  // the smaller id leads: deterministic
  }
  // The first slot (in slot order) of x's class, for naming.
  Slot first_slot(std::size_t x) {
    const std::size_t root = find(x);
    for (const auto& [slot, id] : ids_)
      if (find(id) == root) return slot;
    return {};
  }

 private:
  std::map<Slot, std::size_t> ids_;
  std::vector<std::size_t> parent_;
};

bool declares_types(const Domain& domain, const Problem& problem) {
  if (domain.has_types_section) return true;
  for (const auto& o : problem.objects)
    if (o.type != "object") return true;
  return false;
}

}  // namespace

ObjectRoles object_roles(const Domain& domain, const Problem& problem, bool always_infer) {
  ObjectRoles roles;
  std::vector<TypedName> objects = domain.constants;
  for (const auto& o : problem.objects)
    if (std::none_of(objects.begin(), objects.end(), [&](const TypedName& c) { return c.name == o.name; }))
      objects.push_back(o);
  const bool typed = declares_types(domain, problem);
  if (typed && !always_infer) {
    for (const auto& o : objects) {
      roles.role_of[o.name] = o.type;
      roles.objects_of[o.type].push_back(o.name);
    }
    return roles;
  }
  roles.inferred = true;
  std::set<std::string> fluent;
  for (const auto& a : domain.actions) {
    for (const auto& e : a.add_effects) fluent.insert(e.predicate);
    for (const auto& e : a.delete_effects) fluent.insert(e.predicate);
  }
  // 2. Fluent slots one parameter fills are one class.
  SlotClasses classes;
  for (const auto& a : domain.actions) {
    std::vector<std::vector<std::size_t>> filled(a.parameters.size());
    auto note = [&](const Atom& atom) {
      if (atom.predicate == "=" || !fluent.count(atom.predicate)) return;
      for (std::size_t k = 0; k < atom.args.size(); ++k)
        if (atom.args[k].parameter >= 0)
          filled[static_cast<std::size_t>(atom.args[k].parameter)].push_back(classes.id({atom.predicate, k}));
    };
    for (const auto& l : a.precondition) note(l.atom);
    for (const auto& e : a.add_effects) note(e);
    for (const auto& e : a.delete_effects) note(e);
    for (const auto& slots : filled)
      for (std::size_t k = 1; k < slots.size(); ++k) classes.join(slots[0], slots[k]);
  }
  // 3. Signatures: static slots by name, fluent slots by class.
  std::map<std::string, std::set<std::string>> signature;
  std::map<std::string, std::set<std::string>> unary_static;
  auto visit = [&](const GroundAtom& atom) {
    for (std::size_t k = 0; k < atom.args.size(); ++k) {
      const std::string& object = atom.args[k];
      if (fluent.count(atom.predicate)) {
        const Slot first = classes.first_slot(classes.id({atom.predicate, k}));
        signature[object].insert("~" + first.first + "/" + std::to_string(first.second + 1));
      } else {
        signature[object].insert(atom.predicate + "/" + std::to_string(k + 1));
        if (atom.args.size() == 1) unary_static[object].insert(atom.predicate);
      }
    }
  };
  for (const auto& atom : problem.init) visit(atom);
  for (const auto& literal : problem.goal) visit(literal.atom);
  // Role names: a signature's static unary predicates, else its first entry; two signatures with
  // one name get "#2", "#3" in order of their first object.
  std::map<std::set<std::string>, std::string> name_of;
  std::set<std::string> used;
  for (const auto& o : objects) {
    const auto sig_it = signature.find(o.name);
    std::set<std::string> sig = sig_it == signature.end() ? std::set<std::string>{} : sig_it->second;
    const bool unused = sig.empty();
    const std::string first_entry = unused ? "" : *sig.begin();
    if (typed) sig.insert("\x01" + o.type);  // never one role across types
    auto named = name_of.find(sig);
    if (named == name_of.end()) {
      std::string name;
      if (unused) name = "unused";
      else if (const auto u = unary_static.find(o.name); u != unary_static.end())
        for (const auto& p : u->second) name += (name.empty() ? "" : "+") + p;
      else name = first_entry.front() == '~' ? first_entry.substr(1) : first_entry;
      if (typed) name = o.type + ":" + name;
      std::string unique = name;
      for (int n = 2; used.count(unique); ++n) unique = name + "#" + std::to_string(n);
      used.insert(unique);
      named = name_of.emplace(sig, unique).first;
    }
    roles.role_of[o.name] = named->second;
    roles.objects_of[named->second].push_back(o.name);
  }
  return roles;
}

}  // namespace explica::planner
