// Grounding by relaxed reachability: a fixpoint over action schemas that matches positive
// preconditions against the facts reachable so far (negative fluent preconditions are ignored,
// which over-approximates, so no reachable operator is lost).
//
// Memory: a small file can ground to billions of operators (an action with eight parameters over
// fifty objects), so the tables are costed as they grow (MemoryBudget below) and grounding stops
// with GroundingLimitError at GroundingLimits::memory_mb, checked at every new fact and every new
// operator binding, not after the fact.
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "planner/task.hpp"

namespace explica::planner {

std::size_t default_grounding_memory_mb() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page_size = ::sysconf(_SC_PAGE_SIZE);
  std::size_t mb = 4096;
  if (pages > 0 && page_size > 0)
    mb = std::min<std::size_t>(mb, static_cast<std::size_t>(pages) / 4 * static_cast<std::size_t>(page_size) >> 20);
  return std::max<std::size_t>(mb, 256);
}

GroundingLimitError::GroundingLimitError(std::size_t limit_mb, std::size_t facts, std::size_t operators)
    : std::runtime_error("grounding needs more than " + std::to_string(limit_mb) + " MB (facts " + std::to_string(facts) +
                         ", operators " + std::to_string(operators) + " so far); raise --memory-limit"),
      limit_mb_(limit_mb),
      facts_(facts),
      operators_(operators) {}

namespace {

// Estimated bytes of grounding's tables.  The constants are what libstdc++ on 64-bit Linux spends
// per element, heap headers included: a hash node with its cached hash (32), a vector header
// (24), a small heap block's header (16).  They need only be right to a small factor.
class MemoryBudget {
 public:
  explicit MemoryBudget(std::size_t limit_mb)
      : limit_mb_(limit_mb == 0 ? default_grounding_memory_mb() : limit_mb),
        limit_bytes_(limit_mb_ > (std::numeric_limits<std::size_t>::max() >> 20) ? std::numeric_limits<std::size_t>::max()
                                                                                 : limit_mb_ << 20) {}

  static constexpr std::size_t kHashNode = 32, kVector = 24, kBlock = 16;
  static std::size_t int_vector(std::size_t n) { return kVector + kBlock + 4 * n; }

  // A reachable or static fact of `arity` arguments: its tuple in the set, its copy in the
  // per-predicate list, later its id in the fact index, its printed name and the name's index.
  void add_fact(std::size_t arity, std::size_t name_bytes) {
    ++facts_;
    charge(2 * (kHashNode + int_vector(arity + 1)) + int_vector(arity + 1) + 2 * (kHashNode + 32 + kBlock + name_bytes));
  }
  // A new operator binding: the binding twice (seen set, flat list), the add-effect tuples of the
  // round, then the Operator with its fact lists, its name and the name's index.
  void add_operator(std::size_t arity, std::size_t fact_refs, std::size_t add_effects, std::size_t name_bytes) {
    ++operators_;
    charge(kHashNode + int_vector(arity) + 8 * arity + add_effects * int_vector(arity + 1) + sizeof(Operator) +
           4 * (kBlock + 4 * fact_refs) + 2 * (32 + kBlock + name_bytes) + kHashNode);
  }
  void add_bytes(std::size_t bytes) { charge(bytes); }

 private:
  void charge(std::size_t bytes) {
    used_ += bytes;
    if (used_ > limit_bytes_) throw GroundingLimitError(limit_mb_, facts_, operators_);
  }

  std::size_t limit_mb_, limit_bytes_;
  std::size_t used_ = 0, facts_ = 0, operators_ = 0;
};

using Tuple = std::vector<int>;  // predicate index followed by object indices

struct TupleHash {
  std::size_t operator()(const Tuple& t) const {
    std::size_t h = 1469598103934665603ull;
    for (int v : t) h = (h ^ static_cast<std::size_t>(v + 1)) * 1099511628211ull;
    return h;
  }
};

// An atom of a schema with its terms resolved: >= 0 parameter index, < 0 object -(id + 1).
struct ResolvedAtom {
  int predicate = -1;  // -1 for equality
  std::vector<int> terms;
  bool negated = false;
  const Atom* source = nullptr;
};

}  // namespace

class TaskBuilder {
 public:
  TaskBuilder(const Domain& d, const Problem& p, const GroundingLimits& limits) : d_(d), p_(p), budget_(limits.memory_mb) {}

  Task build() {
    index_objects();
    index_predicates();
    read_init();
    std::vector<std::vector<int>> bindings(d_.actions.size());
    reach_fixpoint(bindings);
    Task t;
    t.domain_name_ = d_.name;
    t.problem_name_ = p_.name;
    t.warnings_ = d_.warnings;
    t.warnings_.insert(t.warnings_.end(), p_.warnings.begin(), p_.warnings.end());
    number_facts(t);
    make_operators(t, bindings);
    make_goal(t);
    t.domain_ = std::make_shared<Domain>(d_);
    t.problem_ = std::make_shared<Problem>(p_);
    return t;
  }

 private:
  void index_objects() {
    for (const auto& o : p_.objects) {
      budget_.add_bytes(2 * (2 * (32 + MemoryBudget::kBlock + o.name.size())) + MemoryBudget::kHashNode);
      object_index_[o.name] = static_cast<int>(object_names_.size());
      object_names_.push_back(o.name);
      object_types_.push_back(o.type);
    }
  }

  int object_id(const std::string& name) const { return object_index_.at(name); }

  void index_predicates() {
    for (std::size_t i = 0; i < d_.predicates.size(); ++i) predicate_index_[d_.predicates[i].name] = static_cast<int>(i);
    fluent_.assign(d_.predicates.size(), false);
    for (const auto& a : d_.actions) {
      for (const auto& e : a.add_effects) fluent_[static_cast<std::size_t>(predicate_index_.at(e.predicate))] = true;
      for (const auto& e : a.delete_effects) fluent_[static_cast<std::size_t>(predicate_index_.at(e.predicate))] = true;
    }
    by_predicate_.assign(d_.predicates.size(), {});
    schemas_.resize(d_.actions.size());
    for (std::size_t a = 0; a < d_.actions.size(); ++a) resolve_schema(d_.actions[a], schemas_[a]);
  }

  struct Schema {
    std::vector<ResolvedAtom> pre, add, del;
    std::vector<std::vector<bool>> allowed;  // per parameter: objects of its type
  };

  ResolvedAtom resolve(const Atom& atom, bool negated) const {
    ResolvedAtom r;
    r.predicate = atom.predicate == "=" ? -1 : predicate_index_.at(atom.predicate);
    r.negated = negated;
    r.source = &atom;
    for (const auto& t : atom.args) {
      if (t.parameter >= 0) {
        r.terms.push_back(t.parameter);
      } else {
        auto it = object_index_.find(t.constant);
        if (it == object_index_.end()) throw PddlError(atom.where, "undefined constant '" + t.constant + "'");
        r.terms.push_back(-(it->second + 1));
      }
    }
    return r;
  }

  void resolve_schema(const ActionSchema& a, Schema& s) {
    for (const auto& l : a.precondition) s.pre.push_back(resolve(l.atom, l.negated));
    for (const auto& e : a.add_effects) s.add.push_back(resolve(e, false));
    for (const auto& e : a.delete_effects) s.del.push_back(resolve(e, false));
    for (const auto& param : a.parameters) {
      budget_.add_bytes(MemoryBudget::kVector + object_names_.size() / 8);
      std::vector<bool> ok(object_names_.size());
      for (std::size_t o = 0; o < object_names_.size(); ++o) ok[o] = d_.is_subtype(object_types_[o], param.type);
      s.allowed.push_back(std::move(ok));
    }
  }

  // Printed length of a fact or operator name: "(" name, " " arg per argument, ")".
  std::size_t printed_length(const std::string& name, const std::vector<int>& objects, std::size_t first) const {
    std::size_t n = 2 + name.size();
    for (std::size_t k = first; k < objects.size(); ++k) n += 1 + object_names_[static_cast<std::size_t>(objects[k])].size();
    return n;
  }
  void charge_fact(const Tuple& t) {
    budget_.add_fact(t.size() - 1, printed_length(d_.predicates[static_cast<std::size_t>(t[0])].name, t, 1));
  }

  bool add_reachable(Tuple t) {
    if (reachable_.count(t)) return false;
    charge_fact(t);
    reachable_.insert(t);
    by_predicate_[static_cast<std::size_t>(t[0])].push_back(std::move(t));
    return true;
  }

  void read_init() {
    for (const auto& a : p_.init) {
      if (a.predicate == "=") continue;
      Tuple t{predicate_index_.at(a.predicate)};
      for (const auto& arg : a.args) t.push_back(object_id(arg));
      if (fluent_[static_cast<std::size_t>(t[0])]) {
        add_reachable(t);
        init_fluent_.push_back(t);
      } else if (!static_.count(t)) {
        charge_fact(t);
        static_.insert(t);
        by_predicate_[static_cast<std::size_t>(t[0])].push_back(t);
      }
    }
  }

  // Positive atoms in the order that binds variables earliest (most bound terms, statics first).
  std::vector<int> match_order(const Schema& s) const {
    std::vector<int> order;
    std::vector<bool> bound(s.allowed.size(), false), used(s.pre.size(), false);
    for (;;) {
      int best = -1;
      long best_score = -1;
      for (std::size_t i = 0; i < s.pre.size(); ++i) {
        const auto& a = s.pre[i];
        if (used[i] || a.negated || a.predicate < 0) continue;
        long boundc = 0;
        for (int t : a.terms) boundc += (t < 0 || bound[static_cast<std::size_t>(t)]) ? 1 : 0;
        long score = boundc * 4 + (fluent_[static_cast<std::size_t>(a.predicate)] ? 0 : 2) + (a.terms.empty() ? 1 : 0);
        if (score > best_score) best_score = score, best = static_cast<int>(i);
      }
      if (best < 0) return order;
      used[static_cast<std::size_t>(best)] = true;
      order.push_back(best);
      for (int t : s.pre[static_cast<std::size_t>(best)].terms)
        if (t >= 0) bound[static_cast<std::size_t>(t)] = true;
    }
  }

  template <class OnBinding>
  void enumerate(const Schema& s, const std::vector<int>& order, std::size_t depth, std::vector<int>& binding,
                 OnBinding& on_binding) {
    if (depth < order.size()) {
      const ResolvedAtom& a = s.pre[static_cast<std::size_t>(order[depth])];
      const auto& candidates = by_predicate_[static_cast<std::size_t>(a.predicate)];
      const std::size_t n = candidates.size();  // facts added meanwhile wait for the next round
      std::vector<int> newly_bound;
      for (std::size_t c = 0; c < n; ++c) {
        const Tuple& t = candidates[c];
        newly_bound.clear();
        bool ok = true;
        for (std::size_t k = 0; k < a.terms.size() && ok; ++k) {
          int term = a.terms[k], value = t[k + 1];
          if (term < 0) {
            ok = -(term + 1) == value;
          } else if (binding[static_cast<std::size_t>(term)] >= 0) {
            ok = binding[static_cast<std::size_t>(term)] == value;
          } else if (!s.allowed[static_cast<std::size_t>(term)][static_cast<std::size_t>(value)]) {
            ok = false;
          } else {
            binding[static_cast<std::size_t>(term)] = value;
            newly_bound.push_back(term);
          }
        }
        if (ok) enumerate(s, order, depth + 1, binding, on_binding);
        for (int v : newly_bound) binding[static_cast<std::size_t>(v)] = -1;
      }
      return;
    }
    // Parameters no positive atom mentions range over their type.
    for (std::size_t p = 0; p < binding.size(); ++p) {
      if (binding[p] >= 0) continue;
      for (std::size_t o = 0; o < object_names_.size(); ++o) {
        if (!s.allowed[p][o]) continue;
        binding[p] = static_cast<int>(o);
        enumerate(s, order, depth, binding, on_binding);
      }
      binding[p] = -1;
      return;
    }
    if (static_conditions_hold(s, binding)) on_binding(binding);
  }

  int value_of(int term, const std::vector<int>& binding) const {
    return term < 0 ? -(term + 1) : binding[static_cast<std::size_t>(term)];
  }

  Tuple ground_tuple(const ResolvedAtom& a, const std::vector<int>& binding) const {
    Tuple t{a.predicate};
    for (int term : a.terms) t.push_back(value_of(term, binding));
    return t;
  }

  bool static_conditions_hold(const Schema& s, const std::vector<int>& binding) const {
    for (const auto& a : s.pre) {
      if (a.predicate < 0) {
        bool equal = value_of(a.terms[0], binding) == value_of(a.terms[1], binding);
        if (equal == a.negated) return false;
      } else if (a.negated && !fluent_[static_cast<std::size_t>(a.predicate)]) {
        if (static_.count(ground_tuple(a, binding))) return false;
      }
    }
    return true;
  }

  void reach_fixpoint(std::vector<std::vector<int>>& bindings) {
    std::vector<std::unordered_set<Tuple, TupleHash>> seen(schemas_.size());
    std::vector<std::vector<int>> orders;
    for (const auto& s : schemas_) orders.push_back(match_order(s));
    bool changed = true;
    while (changed) {
      changed = false;
      for (std::size_t a = 0; a < schemas_.size(); ++a) {
        const Schema& s = schemas_[a];
        std::vector<int> binding(s.allowed.size(), -1);
        std::vector<Tuple> new_facts;
        const std::size_t fact_refs = s.pre.size() + s.add.size() + s.del.size();
        auto on_binding = [&](const std::vector<int>& b) {
          if (seen[a].count(b)) return;
          budget_.add_operator(b.size(), fact_refs, s.add.size(), printed_length(d_.actions[a].name, b, 0));
          seen[a].insert(b);
          if (b.empty()) parameterless_reached_.insert(a);
          bindings[a].insert(bindings[a].end(), b.begin(), b.end());
          for (const auto& e : s.add) new_facts.push_back(ground_tuple(e, b));
        };
        enumerate(s, orders[a], 0, binding, on_binding);
        for (auto& f : new_facts) changed |= add_reachable(std::move(f));
      }
    }
  }

  std::string tuple_name(const Tuple& t) const {
    std::vector<std::string> args;
    for (std::size_t k = 1; k < t.size(); ++k) args.push_back(object_names_[static_cast<std::size_t>(t[k])]);
    return format_atom(d_.predicates[static_cast<std::size_t>(t[0])].name, args);
  }

  void number_facts(Task& t) {
    std::vector<Tuple> facts(reachable_.begin(), reachable_.end());
    std::sort(facts.begin(), facts.end());
    for (auto& f : facts) {
      FactId id = static_cast<FactId>(t.fact_names_.size());
      fact_id_[f] = id;
      t.fact_names_.push_back(tuple_name(f));
      t.fact_index_[t.fact_names_.back()] = id;
    }
    std::vector<Tuple> statics(static_.begin(), static_.end());
    std::sort(statics.begin(), statics.end());
    for (auto& f : statics) {
      t.static_facts_.push_back(tuple_name(f));
      t.static_index_.insert(t.static_facts_.back());
    }
    std::sort(t.static_facts_.begin(), t.static_facts_.end());
    for (auto& f : init_fluent_) t.init_.push_back(fact_id_.at(f));
    std::sort(t.init_.begin(), t.init_.end());
    t.init_.erase(std::unique(t.init_.begin(), t.init_.end()), t.init_.end());
  }

  static void sort_unique(std::vector<FactId>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }

  std::int64_t operator_cost(const ActionSchema& a, const std::vector<int>& b) const {
    if (!p_.minimize_total_cost) return 1;
    if (!a.cost.present) return 0;
    if (!a.cost.function) return a.cost.constant;
    std::vector<std::string> args;
    for (const auto& term : a.cost.function->args)
      args.push_back(term.parameter >= 0 ? object_names_[static_cast<std::size_t>(b[static_cast<std::size_t>(term.parameter)])]
                                         : term.constant);
    std::string key = format_atom(a.cost.function->predicate, args);
    auto it = p_.function_values.find(key);
    if (it == p_.function_values.end())
      throw PddlError(a.cost.function->where, "no value for cost " + key + " in the problem's :init (needed by action '" +
                                                  a.name + "')");
    return it->second;
  }

  void make_operators(Task& t, const std::vector<std::vector<int>>& bindings) {
    for (std::size_t a = 0; a < schemas_.size(); ++a) {
      const Schema& s = schemas_[a];
      const ActionSchema& schema = d_.actions[a];
      const std::size_t arity = s.allowed.size();
      // A reachable parameterless schema leaves no binding values, so it is recorded apart.
      const std::size_t n = arity == 0 ? (reached_parameterless(a) ? 1 : 0) : bindings[a].size() / arity;
      for (std::size_t i = 0; i < n; ++i) {
        std::vector<int> b(bindings[a].begin() + static_cast<long>(i * arity),
                           bindings[a].begin() + static_cast<long>((i + 1) * arity));
        Operator op;
        bool never_applicable = false;
        for (const auto& pre : s.pre) {
          if (pre.predicate < 0 || !fluent_[static_cast<std::size_t>(pre.predicate)]) continue;
          auto it = fact_id_.find(ground_tuple(pre, b));
          if (pre.negated) {
            if (it != fact_id_.end()) op.pre_neg.push_back(it->second);
          } else {
            op.pre.push_back(it->second);
          }
        }
        for (const auto& e : s.add) op.add.push_back(fact_id_.at(ground_tuple(e, b)));
        for (const auto& e : s.del)
          if (auto it = fact_id_.find(ground_tuple(e, b)); it != fact_id_.end()) op.del.push_back(it->second);
        sort_unique(op.pre);
        sort_unique(op.pre_neg);
        sort_unique(op.add);
        sort_unique(op.del);
        for (FactId f : op.pre_neg) never_applicable |= std::binary_search(op.pre.begin(), op.pre.end(), f);
        if (never_applicable) continue;
        std::vector<FactId> del;
        std::set_difference(op.del.begin(), op.del.end(), op.add.begin(), op.add.end(), std::back_inserter(del));
        op.del = std::move(del);
        op.cost = operator_cost(schema, b);
        std::vector<std::string> args;
        for (int v : b) args.push_back(object_names_[static_cast<std::size_t>(v)]);
        op.name = format_atom(schema.name, args);
        t.unit_cost_ = t.unit_cost_ && op.cost == 1;
        t.operator_index_[op.name] = static_cast<OperatorId>(t.operators_.size());
        t.operators_.push_back(std::move(op));
      }
    }
  }

  bool reached_parameterless(std::size_t a) const { return parameterless_reached_.count(a) > 0; }

  void make_goal(Task& t) const {
    for (const auto& lit : p_.goal) {
      const GroundAtom& a = lit.atom;
      std::string name = format_atom(a.predicate, a.args);
      if (a.predicate == "=") {
        bool equal = a.args[0] == a.args[1];
        if (equal == lit.negated) {
          t.goal_.impossible = true;
          t.goal_.impossible_atoms.push_back(lit.negated ? "(not " + name + ")" : name);
        }
        continue;
      }
      Tuple tuple{predicate_index_.at(a.predicate)};
      for (const auto& arg : a.args) tuple.push_back(object_id(arg));
      auto it = fact_id_.find(tuple);
      if (it != fact_id_.end()) {
        (lit.negated ? t.goal_.negated : t.goal_.facts).push_back(it->second);
        continue;
      }
      bool is_static_true = static_.count(tuple) > 0;
      if (is_static_true == lit.negated) {  // statically false, or a fluent atom that can never become true
        t.goal_.impossible = true;
        t.goal_.impossible_atoms.push_back(lit.negated ? "(not " + name + ")" : name);
      }
    }
    sort_unique(t.goal_.facts);
    sort_unique(t.goal_.negated);
  }

  const Domain& d_;
  const Problem& p_;
  std::vector<std::string> object_names_, object_types_;
  std::unordered_map<std::string, int> object_index_;
  std::unordered_map<std::string, int> predicate_index_;
  std::vector<bool> fluent_;
  std::vector<Schema> schemas_;
  std::vector<std::vector<Tuple>> by_predicate_;  // reachable fluent and static facts per predicate
  std::unordered_set<Tuple, TupleHash> reachable_, static_;
  std::vector<Tuple> init_fluent_;
  std::unordered_map<Tuple, FactId, TupleHash> fact_id_;
  std::unordered_set<std::size_t> parameterless_reached_;
  MemoryBudget budget_;
};

Task ground(const Domain& domain, const Problem& problem, const GroundingLimits& limits) {
  return TaskBuilder(domain, problem, limits).build();
}

}  // namespace explica::planner
