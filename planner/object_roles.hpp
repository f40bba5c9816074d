#pragma once
// Object roles of a problem (issue 31): which objects can take each other's place.  In a typed
// domain the role of an object is its type.  In an untyped domain every object is `object`, so
// renaming objects "within their type" (the permute stage) would turn a room into a robot and
// multiply the tasks named after objects (VISIT-$1) by the number of objects; the roles are then
// inferred from the argument positions the objects occupy, as TIM (Fox & Long 1998) and Fast
// Downward's invariant synthesis do from the operators:
//
//  1. A predicate is static when no operator adds or deletes it (room, ball, (adjacent ?a ?b)).
//  2. A slot is a (predicate, argument position).  The fluent slots one operator parameter fills
//     are one class (union-find over every action: gripper's pick(?obj ?room ?g) joins (at 1) and
//     (carry 1), move(?from ?to) joins (at-robby 1) with nothing else), so which fluent slot an
//     object holds in a given state does not matter: a block on the table and one on another
//     block are both in the class of (on 1), (on 2), (ontable 1), (clear 1), (holding 1).
//     Static slots are not joined: they are what tells trucks from packages where both can be
//     (at ?x ?loc) (logistics: (truck 1), (package 1)).
//  3. An object's signature is the set of static slots and fluent classes of every atom of the
//     problem's initial state and goal it appears in; objects with one signature form a role.
//     Objects that appear in no atom share the role "unused".
// Decision: a role is named by the static unary predicates of its signature ("ball", "room",
// "truck"), else by the first slot of its first class ("on/1"), so logs can say what was
// renamed into what.  Constants are objects of the domain, given a role like the rest (the
// permute stage never renames them anyway).  Deterministic: the same domain and problem give the
// same roles, named the same.
#include <map>
#include <string>
#include <vector>

#include "planner/pddl/model.hpp"

namespace explica::planner {

struct ObjectRoles {
  std::map<std::string, std::string> role_of;                  // object name -> role name
  std::map<std::string, std::vector<std::string>> objects_of;  // role name -> objects, in problem order
  bool inferred = false;                                       // false: the roles are the types
};

// Roles of every object of `problem` (and constant of `domain`): the declared types when the
// domain declares types (a :types section or objects of a type other than `object`), else the
// inferred roles above; `always_infer` infers them in a typed domain too (refining each type).
ObjectRoles object_roles(const Domain& domain, const Problem& problem, bool always_infer = false);

}  // namespace explica::planner
