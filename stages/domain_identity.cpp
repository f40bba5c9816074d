// The domain a model was trained on, and the comparison every consumer makes (domain_identity.hpp).
#include "stages/domain_identity.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <list>
#include <stdexcept>

#include "formats/content_hash.hpp"
#include "stages/task_set.hpp"

namespace explica::stages {

DomainIdentity domain_identity(const planner::Domain& domain, std::string_view text) {
  std::vector<std::string> parts;
  for (const auto& p : domain.predicates) parts.push_back("p " + p.name + "/" + std::to_string(p.parameter_types.size()));
  for (const auto& a : domain.actions) parts.push_back("a " + a.name + "/" + std::to_string(a.parameters.size()));
  std::sort(parts.begin(), parts.end());
  std::string canonical;
  for (const auto& p : parts) canonical += p + "\n";
  return {domain.name, fmt::format("{:016x}", formats::hash64(canonical)), fmt::format("{:016x}", formats::hash64(text))};
}

DomainIdentity domain_identity(std::string_view text, const std::string& source) {
  // Per thread, the last few texts: a corpus is one or two domains.
  thread_local std::list<std::pair<std::string, DomainIdentity>> cache;
  for (auto it = cache.begin(); it != cache.end(); ++it)
    if (it->first == text) {
      cache.splice(cache.begin(), cache, it);
      return cache.front().second;
    }
  DomainIdentity identity;
  try {
    identity = domain_identity(planner::parse_domain(text, source), text);
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what());
  }
  cache.emplace_front(std::string(text), identity);
  if (cache.size() > 4) cache.pop_back();
  return identity;
}

std::vector<formats::KeyValue> domain_provenance(const DomainIdentity& domain, const formats::Problem& problem) {
  std::string tasks = "default";
  for (const auto& kv : problem.attributes)
    if (kv.key == kTasksAttribute) tasks = fmt::format("{:016x}", formats::hash64(kv.value));
  return {{std::string(kDomainKey), domain.name},
          {std::string(kDomainSignatureKey), domain.signature},
          {std::string(kDomainHashKey), domain.text_hash},
          {std::string(kTasksHashKey), tasks}};
}

std::vector<DomainIdentity> model_domains(const std::vector<formats::KeyValue>& training) {
  std::vector<DomainIdentity> out;
  for (const auto& kv : training) {
    if (kv.key == kDomainKey) out.push_back({kv.value, "", ""});
    else if (out.empty()) continue;
    else if (kv.key == kDomainSignatureKey) out.back().signature = kv.value;
    else if (kv.key == kDomainHashKey) out.back().text_hash = kv.value;
  }
  return out;
}

std::optional<DomainIdentity> model_domain(const std::vector<formats::KeyValue>& training) {
  const auto all = model_domains(training);
  if (all.empty()) return std::nullopt;
  return all.front();
}

std::optional<std::string> domain_mismatch(const DomainIdentity& trained, const DomainIdentity& given,
                                           std::string* note) {
  if (trained.name != given.name)
    return "the model was trained on domain '" + trained.name + "', this is domain '" + given.name + "'";
  if (!trained.signature.empty() && trained.signature != given.signature)
    return "the model was trained on a domain '" + trained.name +
           "' with other predicates or actions (signature " + trained.signature + ", this one's " + given.signature + ")";
  if (note && !trained.text_hash.empty() && trained.text_hash != given.text_hash)
    *note = "the domain file differs from the one the model was trained on (same name '" + given.name +
            "', same predicates and actions)";
  return std::nullopt;
}

}  // namespace explica::stages
