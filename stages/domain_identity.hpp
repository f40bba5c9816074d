#pragma once
// Which domain a model was trained on (issue 31): a model of rover given to `explain` on gripper
// used to be applied silently.  Every feature sequence carries the identity of its plan's
// domain and task set (FeatureSequence.attributes), the train stage records it in the model's
// training list, and every consumer (score, synthesize, explain, plan --search ff-expd, explica
// score, the labeling page, the Python module) compares it with the domain it is given.
//
// The identity: the domain's name, its signature (predicate names and arities, action names and
// arities, sorted; an FNV/xxHash hex of that text) and the hash of the file's text.  Decision: a
// model is of another domain when the names or the signatures differ; the same name and
// signature with another text (comments, formatting, a changed precondition) is the same domain
// (a warning names the difference, nothing is refused), so reformatting a file keeps its models.
// The task set is recorded too (tasks_hash: the hash of the tasks text, "default" without one),
// for reports; a mismatch there is not refused (the labels say which tasks a model knows).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/records.hpp"
#include "planner/pddl/model.hpp"

namespace explica::stages {

struct DomainIdentity {
  std::string name;       // as the domain file writes it, lower case
  std::string signature;  // hex hash of the sorted predicate and action names with arities
  std::string text_hash;  // hex hash of the file's text
};

DomainIdentity domain_identity(const planner::Domain& domain, std::string_view text);
// From a domain file's text (parsed; cached per thread by text, so a corpus parses it once).
// Throws std::runtime_error naming `source` when it does not parse.
DomainIdentity domain_identity(std::string_view text, const std::string& source);

// The keys a sequence and a model carry: domain, domain_signature, domain_hash, tasks_hash.
inline constexpr std::string_view kDomainKey = "domain", kDomainSignatureKey = "domain_signature",
                                  kDomainHashKey = "domain_hash", kTasksHashKey = "tasks_hash";
std::vector<formats::KeyValue> domain_provenance(const DomainIdentity& domain, const formats::Problem& problem);

// The domain recorded in a model's training list (nullopt for a model that records none: trained
// before issue 31, or from sequences that were not made from plans, e.g. CoNLL text).  A model
// trained on plans of several domains records each (a "domain" key starts the next one):
// model_domains lists them all, and a consumer accepts a domain that matches any of them.
std::optional<DomainIdentity> model_domain(const std::vector<formats::KeyValue>& training);
std::vector<DomainIdentity> model_domains(const std::vector<formats::KeyValue>& training);

// Why a model of `trained` cannot be used on `given` ("the model was trained on domain 'rover',
// this task's domain is 'gripper'"), or nullopt when it can.  `note`, when given, receives the
// warning for a same-named domain whose text differs.
std::optional<std::string> domain_mismatch(const DomainIdentity& trained, const DomainIdentity& given,
                                           std::string* note = nullptr);

}  // namespace explica::stages
