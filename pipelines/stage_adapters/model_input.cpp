// A model file as the stages and commands read it, and the domain check (model_input.hpp).
#include "pipelines/stage_adapters/model_input.hpp"

#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>

#include <fmt/core.h>

#include "crf/model_file.hpp"
#include "formats/record_file_reader.hpp"
#include "pipelines/errors/errors.hpp"
#include "stages/train.hpp"

namespace explica::pipelines {

ModelInput load_model_file(const std::string& path) {
  std::vector<formats::KeyValue> training;
  ModelInput m;
  try {
    m.model = crf::load_model(path, &training);
  } catch (const crf::ModelFileError& e) {
    throw cli::InputError(path + ": " + e.what());
  }
  try {
    m.templates = stages::FeatureTemplates::parse(stages::provenance_value(training, "templates", "paper"));
    m.scheme = stages::parse_label_scheme(stages::provenance_value(training, "label_scheme", "pair"));
    // Every label must decode in that scheme ("current>next" for pair), or scoring and FF-EXPD
    // would fail in the middle of a plan.
    for (std::uint32_t j = 0; j < m.model.label_count(); ++j) stages::decode_step_label(m.model.label_name(j), m.scheme);
  } catch (const std::invalid_argument& e) {
    throw cli::InputError(path + ": " + e.what());
  }
  m.id = formats::RecordFileReader::read_header_and_footer(path).second.content_hash;
  m.path = path;
  m.domains = stages::model_domains(training);
  m.training = std::move(training);
  return m;
}

namespace {
// Each warning once per process (a stage checks every distinct domain text it meets).
void warn_once(const std::string& text) {
  static std::mutex mutex;
  static std::set<std::string> said;
  const std::lock_guard lock(mutex);
  if (said.insert(text).second) fmt::print(stderr, "warning: {}\n", text);
}
}  // namespace

void check_model_domain(const ModelInput& model, const stages::DomainIdentity& given, bool allow_other_domain,
                        const std::string& override_hint) {
  if (model.domains.empty()) {
    warn_once(model.path + ": the model records no domain (trained before explica checked it); it is used on domain '" +
              given.name + "' unchecked");
    return;
  }
  std::string note;
  std::optional<std::string> why;
  for (const auto& trained : model.domains) {
    std::string this_note;
    why = stages::domain_mismatch(trained, given, &this_note);
    if (!why) {
      note = this_note;
      break;
    }
  }
  if (why && model.domains.size() > 1) {
    std::string names;
    for (const auto& d : model.domains) names += (names.empty() ? "'" : ", '") + d.name + "'";
    why = "the model was trained on domains " + names + ", this is domain '" + given.name + "'";
  }
  if (why) {
    if (!allow_other_domain)
      throw cli::InputError(model.path + ": " + *why + " (" + override_hint +
                            " to use it anyway, for domains that share predicates)");
    warn_once(model.path + ": " + *why + "; used anyway (" + override_hint + ")");
    return;
  }
  if (!note.empty()) warn_once(model.path + ": " + note);
}

void check_model_domain(const ModelInput& model, const std::string& domain_pddl, const std::string& source,
                        bool allow_other_domain, const std::string& override_hint) {
  stages::DomainIdentity given;
  try {
    given = stages::domain_identity(domain_pddl, source);
  } catch (const std::runtime_error& e) {
    throw cli::InputError(e.what());
  }
  check_model_domain(model, given, allow_other_domain, override_hint);
}

}  // namespace explica::pipelines
