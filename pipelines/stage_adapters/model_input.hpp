#pragma once
// A CRF model as the stages and commands that use one read it (score, synthesize, explica plan
// --search ff-expd, explain, serve, the Python module): the model with its feature templates and
// label scheme, and the check that it was trained on the task's domain.  Apart from
// adapter_list.hpp so that the planning front of the `explica` binary (pipelines/main.cpp) links
// it without the stage catalog (a linker takes whole object files).
#include <string>
#include <vector>

#include "crf/model.hpp"
#include "formats/records.hpp"
#include "formats/record_stream.hpp"
#include "stages/domain_identity.hpp"
#include "stages/label_encoding.hpp"
#include "stages/plan_features.hpp"

namespace explica::pipelines {

// A stage's model input: the CRF and how its training sequences were made (templates, label
// scheme), which scoring and FF-EXPD must repeat; `id` is the model file's content hash.
struct ModelInput {
  crf::Model model;
  stages::FeatureTemplates templates;
  stages::LabelScheme scheme = stages::LabelScheme::Pair;
  std::string id;
  std::string path;                               // the file, for messages
  std::vector<stages::DomainIdentity> domains;   // what it was trained on (empty: not recorded)
  std::vector<formats::KeyValue> training;  // the file's training list: trainer options, provenance
};
// Refuses a model trained on another domain (stages/domain_identity.hpp): cli::InputError (exit
// 2) "MODEL: the model was trained on domain 'rover', this is domain 'gripper' (OVERRIDE to use
// it anyway, for domains that share predicates)", unless `allow_other_domain`; `override_hint`
// names the flag or parameter of the caller.  A model that records no domain, and a same domain
// with another file text, get a warning on stderr.  Each message is printed once per process.
void check_model_domain(const ModelInput& model, const stages::DomainIdentity& given, bool allow_other_domain,
                        const std::string& override_hint);
// The same for a domain given as PDDL text (a record's domain_pddl).
void check_model_domain(const ModelInput& model, const std::string& domain_pddl, const std::string& source,
                        bool allow_other_domain, const std::string& override_hint);
// A source that checks the domain of every record's problem (cached by text) before passing it
// on: the score and synthesize stages' inputs.  `problem_of` maps a record to its Problem.
template <class R, class ProblemOf>
class ModelDomainCheckedSource final : public formats::RecordSource<R> {
 public:
  ModelDomainCheckedSource(formats::RecordSource<R>& inner, const ModelInput& model, bool allow, std::string hint,
                           ProblemOf problem_of)
      : inner_(inner), model_(model), allow_(allow), hint_(std::move(hint)), problem_of_(problem_of) {}
  bool next(R& record) override {
    if (!inner_.next(record)) return false;
    const formats::Problem& problem = problem_of_(record);
    if (problem.domain_pddl != last_) {
      check_model_domain(model_, problem.domain_pddl, problem.problem_id + "/domain.pddl", allow_, hint_);
      last_ = problem.domain_pddl;
    }
    return true;
  }

 private:
  formats::RecordSource<R>& inner_;
  const ModelInput& model_;
  bool allow_;
  std::string hint_;
  ProblemOf problem_of_;
  std::string last_;
};
// The same from a model file named on a command line (explica score, plan --search ff-expd,
// explain, serve --model, the Python module): bad provenance is a cli::InputError naming the file.
ModelInput load_model_file(const std::string& path);

}  // namespace explica::pipelines
