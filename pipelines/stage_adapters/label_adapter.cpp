#include <fmt/core.h>

#include "formats/label_files.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/label.hpp"

namespace explica::pipelines {
namespace {

// labeler "none": plans pass through with no labels (to score plans nobody labeled).
void pass_unlabeled(formats::RecordSource<formats::Plan>& plans, formats::RecordSink<formats::LabeledPlan>& out) {
  formats::Plan plan;
  while (plans.next(plan)) {
    if (plan.status != "solved") continue;
    formats::LabeledPlan lp;
    lp.plan = std::move(plan);
    lp.labeler = "none";
    out.put(lp);
  }
  out.close();
}

}  // namespace

StageKind label_stage_kind() {
  StageKind k;
  k.name = "label";
  k.version = 1;
  k.summary = "label plans: the rover ground truth, the blocks simulated human, imported human labels, or none";
  k.inputs = {{"plans", "Plan"}};
  k.output_type = "LabeledPlan";
  k.parameters = {
      choice_parameter("labeler", {"rover-oracle", "rover-multilabel", "blocks-uniform-cost", "import", "none"}, "rover-oracle",
                       "who labels the plans"),
      text_parameter("labels_file", "", "for import: a JSON Lines (.jsonl) or CSV (.csv) label file"),
      boolean_parameter("skip_unlabeled", "false", "for import: skip plans the file has no labels for"),
      threads_parameter("0", "workers (0 = one per core; the same bytes for any count)", true),
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::LabelParameters s;
    s.labeler = p.get<std::string>("labeler", "rover-oracle");
    const std::string file = p.get<std::string>("labels_file", "");
    s.skip_plans_without_imported_labels = p.get<bool>("skip_unlabeled", false);
    s.threads = p.get<unsigned>("threads", 0);
    p.finish();
    const Endpoint& in = run.input("plans");
    auto source = open_source<formats::Plan>(in);
    auto sink = progress_sink<formats::LabeledPlan>(run, "label", expected_records(in));
    if (s.labeler == "none") return pass_unlabeled(*source, *sink);
    if (s.labeler == "import") {
      if (file.empty()) throw cli::InputError("label: labeler import needs labels_file");
      for (auto& plan : formats::read_label_file(file)) s.imported.emplace(plan.plan_id, std::move(plan.labels));
      s.labeler = "import:" + file;
    }
    try {
      const auto summary = stages::label(*source, *sink, s);
      if (summary.skipped_unsolved || summary.skipped_without_labels)
        fmt::print(stderr, "[label] {} labeled, {} unsolved skipped, {} without imported labels skipped\n",
                   summary.labeled, summary.skipped_unsolved, summary.skipped_without_labels);
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("label: ") + e.what());
    }
  };
  return k;
}

}  // namespace explica::pipelines
