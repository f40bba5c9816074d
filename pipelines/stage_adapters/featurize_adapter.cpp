#include <fmt/core.h>

#include <set>
#include <string>

#include "pipelines/stage_adapters/adapter_list.hpp"
#include "pipelines/stage_adapters/selection_input.hpp"
#include "stages/featurize.hpp"

namespace explica::pipelines {
namespace {

// Counts the labels of the sequences written (issue 31: state the label space before training):
// distinct CRF labels and, for the pair scheme, the distinct current labels they pair.
class LabelCountingSink final : public formats::RecordSink<formats::FeatureSequence> {
 public:
  explicit LabelCountingSink(std::unique_ptr<formats::RecordSink<formats::FeatureSequence>> inner)
      : inner_(std::move(inner)) {}
  void put(const formats::FeatureSequence& s) override {
    inner_->put(s);
    ++sequences_;
    for (const auto& item : s.items) {
      if (item.label.empty()) continue;
      labels_.insert(item.label);
      current_.insert(item.label.substr(0, item.label.find('>')));
    }
  }
  void close() override { inner_->close(); }
  std::string describe() const {
    std::string text = fmt::format("{} sequences, {} distinct labels", sequences_, labels_.size());
    if (current_.size() != labels_.size())
      text += fmt::format(" (current>next pairs of {} current labels)", current_.size());
    return text;
  }

 private:
  std::unique_ptr<formats::RecordSink<formats::FeatureSequence>> inner_;
  std::set<std::string> labels_, current_;
  std::uint64_t sequences_ = 0;
};

}  // namespace

StageKind featurize_stage_kind() {
  StageKind k;
  k.name = "featurize";
  k.version = 3;  // 3: each sequence records its domain and task set (FeatureSequence v2)
  k.summary = "labeled plans -> CRF feature sequences (one item per action, a_0 = START)";
  k.inputs = {{"plans", "LabeledPlan"}, {kSelectionRole, "CvResult", true}};
  k.parameters_help = "    selection: a cv step's output; featurize then uses the chosen template set (no templates parameter)";
  k.output_type = "FeatureSequence";
  k.sharding = StageSharding::input_records("plans");  // pure per plan
  k.parameters = {
      choice_list_parameter("templates", {"paper", "ours"},
                            {"action", "action_args", "state", "added", "deleted", "lifted", "goal_progress",
                             "optimal_progress", "targets"},
                            "paper", "the feature templates"),
      choice_parameter("label_scheme", {"pair", "current"}, "pair", "pair (current>next) or current"),
      threads_parameter("0", "workers (0 = one per core; the same bytes for any count)", true),
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::FeaturizeParameters s;
    try {
      const auto selection = read_selection(run, "featurize");
      if (selection && p.has("templates"))
        throw cli::InputError("featurize: templates are given twice, as a parameter and by the selection input " +
                              run.input(kSelectionRole).to_string() + " (" + selection->candidate + "); drop one");
      s.templates = stages::FeatureTemplates::parse(selection ? selection->templates
                                                              : p.get<std::string>("templates"));
      // The scheme the candidate was cross-validated with, unless the step says otherwise.
      const std::string scheme = (selection && !p.has("label_scheme")) ? selection->label_scheme : p.get<std::string>("label_scheme");
      if (selection && scheme != selection->label_scheme)
        throw cli::InputError("featurize: label_scheme " + scheme + ", but the selection " + selection->candidate +
                              " was cross-validated with " + selection->label_scheme);
      s.scheme = stages::parse_label_scheme(scheme);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("featurize: ") + e.what());
    }
    s.threads = p.get<unsigned>("threads");
    p.finish();
    const Endpoint& in = run.input("plans");
    auto source = open_source<formats::LabeledPlan>(in);
    LabelCountingSink sink(progress_sink<formats::FeatureSequence>(run, "featurize", expected_records(in)));
    stages::featurize(*source, sink, s);
    fmt::print(stderr, "[featurize] {}\n", sink.describe());
  };
  return k;
}

}  // namespace explica::pipelines
