#include <fmt/core.h>

#include <cmath>

#include "formats/label_files.hpp"
#include "formats/text_file.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/label.hpp"
#include "stages/task_set.hpp"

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

std::string kappa_text(double k) { return std::isfinite(k) ? fmt::format("{:.3f}", k) : "undefined"; }

}  // namespace

std::string read_tasks_file(const std::string& path) {
  std::string text;
  try {
    text = formats::read_text_file(path, "tasks file");
    stages::parse_task_set(text, path);
  } catch (const formats::TextFileError& e) {
    throw cli::InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw cli::InputError(e.what());
  }
  return text;
}

StageKind label_stage_kind() {
  StageKind k;
  k.name = "label";
  // Version 1 still: the panel's parameters are new (horizon and detours too, issue 31: off by
  // default), and every existing labeler writes the same bytes.
  k.version = 1;
  k.summary =
      "label plans: the exact rover ground truth, the blocks simulated human, a panel of simulated annotators, "
      "imported human labels, or none";
  k.inputs = {{"plans", "Plan"}};
  k.output_type = "LabeledPlan";
  k.sharding = StageSharding::input_records("plans");  // pure per plan
  // The panel's defaults are the realistic panel the figure pipelines use: three annotators, 10 %
  // label noise, the third judging by straight-line distance (rules: stages/label_panel.hpp).
  k.parameters = {
      choice_parameter("labeler",
                       {"rover-oracle", "rover-multilabel", "blocks-uniform-cost", "causal", "panel", "import", "none"},
                       "rover-oracle",
                       "who labels the plans (rover-oracle = the exact labeler; rover-multilabel = sets where a move "
                       "serves two tasks; causal = any domain, from the plan's causal links to the public goal; "
                       "panel = simulated annotators)"),
      file_parameter("tasks_file", "",
                     "a tasks file (stages/task_set.hpp: `task NAME: PREDICATE [ARG ...]` lines) attached to every "
                     "plan: the task set of the labeler and of every later stage (default: each problem's own "
                     "'tasks' attribute, else one task per goal predicate)"),
      choice_parameter("base", {"auto", "causal"}, "auto",
                       "for panel: whose judgement the annotators deviate from (auto = the rover/blocks labeler on "
                       "those domains, the causal labeler on any other; causal = the causal labeler always)"),
      file_parameter("labels_file", "", "for import: a JSON Lines (.jsonl) or CSV (.csv) label file"),
      boolean_parameter("skip_unlabeled", "false", "for import: skip plans the file has no labels for"),
      integer_parameter("annotators", 1, 64, "3", "for panel: number of simulated annotators"),
      seed_parameter("1", "for panel: annotator k's seed is derived from it; draws per plan from its plan_id"),
      text_parameter("noise", "0.1",
                     "for panel: probability that a label is replaced by a random task or ∅ (one value, or one per "
                     "annotator comma-separated; a shorter list repeats)"),
      text_parameter("lapses", "0", "for panel: probability that an action is missed and the previous label repeated"),
      text_parameter("distance", "grid,grid,straight",
                     "for panel: grid (paths) or straight (straight-line) distance, per annotator"),
      text_parameter("next", "optimal", "for panel: optimal (the exact rule) or greedy next-task guess, per annotator"),
      text_parameter("tie_break", "none",
                     "for panel: none (a tie between tasks is ∅) or a task order such as OBSERVE>COLLECT>STORE"),
      text_parameter("horizon", "0",
                     "for panel on the causal judgement: an action more than this many causal links from the "
                     "nearest goal atom of G is ∅ for the annotator (0 = none; per annotator, comma-separated)"),
      text_parameter("detours", "false",
                     "for panel on the causal judgement: true = an action undone before use, or inside a loop of "
                     "states, is ∅ for the annotator (per annotator, comma-separated)"),
      text_parameter("switches", "false",
                     "for panel on the causal judgement: true = an action that turns to another task while the one "
                     "it was on is unfinished is ∅ for the annotator (one task at a time; per annotator)"),
      choice_parameter("sequences", {"each", "majority"}, "each",
                       "for panel: one record per annotator (each; training sets) or one majority-vote record per "
                       "plan (majority; sets that are scored)"),
      threads_parameter("0", "workers (0 = one per core; the same bytes for any count)", true),
  };
  k.run = [](StageRun& run) {
    auto& p = run.parameters;
    stages::LabelParameters s;
    s.labeler = p.get<std::string>("labeler");
    const std::string file = p.get<std::string>("labels_file");
    s.skip_plans_without_imported_labels = p.get<bool>("skip_unlabeled");
    const auto annotators = p.get<unsigned>("annotators");
    const auto seed = p.get<std::uint64_t>("seed");
    const auto noise = p.get<std::string>("noise"), lapses = p.get<std::string>("lapses"),
               distance = p.get<std::string>("distance"),
               next = p.get<std::string>("next"), tie_break = p.get<std::string>("tie_break"),
               sequences = p.get<std::string>("sequences"), base = p.get<std::string>("base"),
               horizon = p.get<std::string>("horizon"), detours = p.get<std::string>("detours"),
               switches = p.get<std::string>("switches");
    const std::string tasks_file = p.get<std::string>("tasks_file");
    s.threads = p.get<unsigned>("threads");
    p.finish();
    if (s.labeler == "panel") {
      try {
        s.panel = stages::parse_panel_parameters(annotators, seed, noise, lapses, distance, next, tie_break, sequences,
                                                 base, horizon, detours, switches);
      } catch (const std::invalid_argument& e) {
        throw cli::InputError(std::string("label: ") + e.what());
      }
    }
    if (!tasks_file.empty()) {
      s.tasks = read_tasks_file(tasks_file);
      s.tasks_source = tasks_file;
    }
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
      if (s.labeler == "panel") {
        for (const auto& line : stages::describe_panel(s.panel, summary.judged)) fmt::print(stderr, "[label] annotator {}\n", line);
        const auto& a = summary.agreement;
        fmt::print(stderr,
                   "[label] panel agreement over {} actions of {} plans: Fleiss' kappa current {}, next {}, pair {}; "
                   "annotators disagree on {:.1f} % of the actions\n",
                   a.pair.subjects(), a.plans, kappa_text(a.current.kappa()), kappa_text(a.next.kappa()),
                   kappa_text(a.pair.kappa()), 100 * a.pair.disagreement());
      }
    } catch (const std::invalid_argument& e) {
      throw cli::InputError(std::string("label: ") + e.what());
    }
  };
  return k;
}

}  // namespace explica::pipelines
