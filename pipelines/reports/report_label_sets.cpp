// The label-set section of a report (kind "label_sets"): how often actions carry a set of tasks
// (the paper's L = 2^T) in the ground truth (LabeledPlan inputs) and in the CRF's predictions
// (Score inputs), and which sets occur, so a multi-label run shows that multi-label actions
// exist and whether the model learned to predict them.
#include <fmt/core.h>

#include <algorithm>
#include <map>
#include <vector>

#include "formats/record_file_reader.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "pipelines/reports/report_kinds.hpp"
#include "stages/label_encoding.hpp"

namespace explica::pipelines {
namespace {

struct SetCounts {
  std::size_t plans = 0, actions = 0, empty = 0, single = 0, sets = 0, next_sets = 0;
  std::map<std::string, std::size_t> set_labels;  // "COLLECT+OBSERVE" -> actions with that current label
  void add(const std::vector<formats::StepLabel>& labels) {
    ++plans;
    for (std::size_t i = 1; i < labels.size(); ++i) {  // a_1..a_N: START is no task
      ++actions;
      const auto& current = labels[i].current;
      if (current.empty()) ++empty;
      else if (current.size() == 1) ++single;
      else {
        ++sets;
        ++set_labels[stages::encode_label_set(current)];
      }
      next_sets += labels[i].next.size() > 1;
    }
  }
};

std::string share(std::size_t part, std::size_t whole) {
  return whole ? fmt::format("{:.1f} %", 100.0 * double(part) / double(whole)) : "–";
}

}  // namespace

std::string write_label_sets_report(const ReportContext& c) {
  std::string csv = "input,kind,plans,actions,empty,one_task,set,next_set,most_frequent_set\n";
  std::string md =
      "Current labels of the real actions a_1..a_N: ∅ (inexplicable), one task, or a set of tasks (an action serving "
      "several at once); *next sets* = next labels listing several candidate tasks.\n\n"
      "| input | labels | plans | actions | ∅ | one task | set | next sets | most frequent sets |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [label, step] : c.report.inputs) {
    const auto path = c.input_path(step);
    const std::string type = formats::RecordFileReader::read_header_and_footer(path).first.record_type;
    SetCounts counts;
    if (type == "Score") {
      formats::RecordFileSource<formats::Score> source(path);
      formats::Score s;
      while (source.next(s)) counts.add(s.predicted);
    } else {
      formats::RecordFileSource<formats::LabeledPlan> source(path);
      formats::LabeledPlan p;
      while (source.next(p)) counts.add(p.labels);
    }
    std::vector<std::pair<std::string, std::size_t>> frequent(counts.set_labels.begin(), counts.set_labels.end());
    std::stable_sort(frequent.begin(), frequent.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    std::string top;
    for (std::size_t k = 0; k < frequent.size() && k < 3; ++k)
      top += fmt::format("{}{{{}}} × {}", k ? ", " : "", frequent[k].first, frequent[k].second);
    const char* kind = type == "Score" ? "predicted" : "truth";
    csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", label, kind, counts.plans, counts.actions, counts.empty,
                       counts.single, counts.sets, counts.next_sets, frequent.empty() ? "" : frequent[0].first);
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", label, kind, counts.plans, counts.actions,
                      share(counts.empty, counts.actions), share(counts.single, counts.actions),
                      share(counts.sets, counts.actions), share(counts.next_sets, counts.actions),
                      top.empty() ? "–" : top);
  }
  c.write_csv(c.report.id + ".csv", csv);
  return md;
}

}  // namespace explica::pipelines
