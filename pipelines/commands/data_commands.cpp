// explica measure | generate | label | labels export/import | datasets write-blocks: the data
// side — where problems and labels come from, and θ/β of labeled plans.  Thin wrappers: they
// open files and call the stages.
#include <fmt/core.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include "formats/json_file.hpp"
#include "formats/json_fields.hpp"
#include "formats/json_view.hpp"
#include "formats/label_files.hpp"
#include "formats/output_files.hpp"
#include "formats/record_file_stream.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/endpoints/output_paths.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/blocks/blocks_paper_sets.hpp"
#include "stages/generate.hpp"
#include "stages/label.hpp"
#include "stages/measures/label_measures.hpp"
#include "stages/task_set.hpp"

namespace explica::cli {
namespace {

namespace fs = std::filesystem;
using pipelines::flag_check;
using pipelines::output_folder_exists;

// A flag that sets a generate parameter is checked as the stage checks it.
CLI::Validator generate_check(const std::string& parameter, const std::string& flag) {
  return flag_check(pipelines::stage_parameter("generate", parameter), flag);
}

bool is_record_file(const std::string& path) { return fs::path(path).extension() == ".rec"; }

formats::LabelFileFormat input_format(const std::string& path, const std::string& format) {
  try {
    return format.empty() ? formats::label_file_format_of(path) : formats::label_file_format_named(format);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
}

std::vector<formats::PlanLabels> read_labels(const std::string& path, const std::string& format,
                                             const std::set<std::string>* tasks = nullptr) {
  try {
    return formats::read_label_file(path, input_format(path, format), tasks);
  } catch (const formats::LabelFileError& e) {
    throw InputError(e.what());
  }
}

// Labels from a label file, or from a record file of LabeledPlan records (*.rec).
std::vector<formats::PlanLabels> read_any_labels(const std::string& path, const std::string& format) {
  if (!is_record_file(path) || !format.empty()) return read_labels(path, format);
  std::vector<formats::PlanLabels> plans;
  formats::RecordFileSource<formats::LabeledPlan> source(path);
  formats::LabeledPlan record;
  while (source.next(record)) plans.push_back({record.plan.plan_id, record.labels});
  return plans;
}

// ---- measure

struct MeasureArguments {
  std::string labels, format, print = "jsonl", explicability = "eq6", predictability = "eq7";
};

int measure(const MeasureArguments& a) {
  std::unique_ptr<stages::measures::ExplicabilityMeasure> theta;
  std::unique_ptr<stages::measures::PredictabilityMeasure> beta;
  try {
    theta = stages::measures::make_explicability_measure(a.explicability);
    beta = stages::measures::make_predictability_measure(a.predictability);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (a.print != "jsonl" && a.print != "csv") throw InputError("--print must be jsonl or csv");
  const auto plans = read_any_labels(a.labels, a.format);
  std::ios::sync_with_stdio(false);
  if (a.print == "csv") std::cout << "plan_id,theta,beta\n";
  for (const auto& plan : plans) {
    const double t = (*theta)(plan.labels), b = (*beta)(plan.labels);
    if (a.print == "csv") {
      formats::Json id = plan.plan_id;  // quoted like JSON strings: safe in CSV for ids with commas
      std::cout << (plan.plan_id.find_first_of(",\"\n") == std::string::npos ? plan.plan_id : id.dump()) << ','
                << formats::Json(t).dump() << ',' << formats::Json(b).dump() << '\n';
    } else {
      formats::Json line;
      line["plan_id"] = plan.plan_id;
      line["theta"] = t;
      line["beta"] = b;
      std::cout << line.dump() << '\n';
    }
  }
  std::cout.flush();
  return kExitOk;
}

// ---- generate

struct GenerateArguments {
  stages::GenerateParameters parameters;
  std::string output, grid = "4x4", resources = "1-3", storage = "1-3", observations = "1-3", hidden;
  int max_hidden = 3;
  std::string tower_height = "3", extra_blocks = "0-2", heavy = "1-2";
  std::string manifest, split;
};

std::pair<int, int> parse_range(const std::string& text, const std::string& option) {
  try {
    const auto dash = text.find('-');
    std::size_t used = 0;
    const int low = std::stoi(text.substr(0, dash), &used);
    if (used != text.substr(0, dash).size()) throw std::invalid_argument(text);
    int high = low;
    if (dash != std::string::npos) {
      const std::string rest = text.substr(dash + 1);
      high = std::stoi(rest, &used);
      if (used != rest.size()) throw std::invalid_argument(text);
    }
    return {low, high};
  } catch (const std::exception&) {
    throw InputError(option + ": expected N or MIN-MAX, got '" + text + "'");
  }
}

void write_problems(const std::vector<formats::Problem>& problems, const std::string& output, const std::string& header) {
  formats::RecordFileSink<formats::Problem> sink(output, header);
  for (const auto& p : problems) sink.put(p);
  sink.close();
}

int generate_from_manifest(const GenerateArguments& a) {
  formats::Json manifest;
  try {
    manifest = formats::read_json_file(a.manifest);
  } catch (const formats::JsonFileError& e) {
    throw InputError(e.what());
  }
  if (!manifest.is_object() || !manifest.contains("problems")) throw InputError(a.manifest + ": not a blocks manifest");
  std::vector<formats::Problem> problems;
  try {  // exact JSON types (formats/json_fields.hpp): a generator_seed of 1.5 is refused, not seed 1
    const formats::JsonFields<formats::Json> top(manifest, a.manifest + ": ");
    const auto& list = top.list("problems");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const auto entry = top.element("problems", i);
      if (!a.split.empty() && entry.string("split") != a.split) continue;
      const auto layout = stages::blocks::layout_from_json(entry.at("layout").dump());
      problems.push_back(
          stages::blocks::blocks_problem(layout, entry.string("problem_id"), entry.unsigned_integer("generator_seed")));
    }
  } catch (const formats::JsonFieldError& e) {
    throw InputError(std::string(e.what()) + " (not a blocks manifest)");
  }
  formats::Json header;
  header["stage"] = "generate";
  header["manifest"] = fs::path(a.manifest).filename().string();
  header["split"] = a.split;
  write_problems(problems, a.output, header.dump());
  fmt::print(stderr, "{}: {} blocks problems from {}\n", a.output, problems.size(), a.manifest);
  return kExitOk;
}

int generate(GenerateArguments a) {
  if (!a.manifest.empty()) return generate_from_manifest(a);
  auto& p = a.parameters;
  const auto x = a.grid.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument(a.grid);
    p.rover.width = std::stoi(a.grid.substr(0, x));
    p.rover.height = std::stoi(a.grid.substr(x + 1));
  } catch (const std::exception&) {
    throw InputError("--grid: expected WxH, got '" + a.grid + "'");
  }
  std::tie(p.rover.min_resources, p.rover.max_resources) = parse_range(a.resources, "--resources");
  std::tie(p.rover.min_storage, p.rover.max_storage) = parse_range(a.storage, "--storage");
  std::tie(p.rover.min_observations, p.rover.max_observations) = parse_range(a.observations, "--observations");
  if (a.hidden.empty()) a.hidden = "1-" + std::to_string(a.max_hidden);
  std::tie(p.rover.min_hidden, p.rover.max_hidden) = parse_range(a.hidden, "--hidden");
  std::tie(p.blocks.min_height, p.blocks.max_height) = parse_range(a.tower_height, "--tower-height");
  std::tie(p.blocks.min_extra_blocks, p.blocks.max_extra_blocks) = parse_range(a.extra_blocks, "--extra-blocks");
  std::tie(p.blocks.min_heavy, p.blocks.max_heavy) = parse_range(a.heavy, "--heavy");
  try {
    if (p.domain == "rover") p.rover.check();
    else if (p.domain == "blocks") p.blocks.check();
    else throw std::invalid_argument("--domain must be rover or blocks");
    formats::RecordFileSink<formats::Problem> sink(a.output, p.to_json());
    stages::generate(sink, p);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  fmt::print(stderr, "{}: {} {} problems, seed {}\n", a.output, p.count, p.domain, p.seed);
  return kExitOk;
}

// ---- label, labels import / export

std::map<std::string, std::vector<formats::StepLabel>> label_map(const std::vector<formats::PlanLabels>& plans) {
  std::map<std::string, std::vector<formats::StepLabel>> map;
  for (const auto& p : plans) map[p.plan_id] = p.labels;
  return map;
}

int run_label_stage(const std::string& plans_path, stages::LabelParameters parameters, const std::string& output) {
  formats::RecordFileSource<formats::Plan> source(plans_path);
  formats::Json header;
  header["stage"] = "label";
  header["labeler"] = parameters.labeler;
  formats::RecordFileSink<formats::LabeledPlan> sink(output, header.dump());
  stages::LabelSummary summary;
  try {
    summary = stages::label(source, sink, parameters);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  fmt::print(stderr, "{}: {} labeled plans ({} unsolved skipped, {} without labels skipped)\n", output,
             summary.labeled, summary.skipped_unsolved, summary.skipped_without_labels);
  return kExitOk;
}

int labels_export(const std::string& input, const std::string& output, const std::string& format) {
  formats::RecordFileSource<formats::LabeledPlan> source(input);
  std::vector<formats::PlanLabels> plans;
  formats::LabeledPlan record;
  while (source.next(record)) plans.push_back({record.plan.plan_id, record.labels});
  const auto out_format = input_format(output.empty() ? "-.jsonl" : output, format);
  try {
    if (output.empty() || output == "-") formats::write_labels(std::cout, plans, out_format);
    else formats::write_label_file(output, plans, out_format);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  return kExitOk;
}

// ---- datasets write-blocks

int write_blocks_sets(const std::string& directory) {
  pipelines::require_output_folder(fs::path(directory).lexically_normal(), "DIR");
  const auto sets = stages::blocks::paper_blocks_sets();
  fs::create_directories(fs::path(directory) / "train");
  fs::create_directories(fs::path(directory) / "test");
  auto write_text = [](const fs::path& path, const std::string& text) {
    try {
      formats::replace_file(path, text);  // never in place (formats/output_files.hpp)
    } catch (const formats::OutputFileError& e) {
      throw InputError(e.what());
    }
  };
  write_text(fs::path(directory) / "domain.pddl", std::string(stages::blocks::domain_pddl()));
  formats::Json manifest;
  manifest["name"] = "heavy-blocks, after Zhang et al. ICRA 2017 Sec. V.B";
  manifest["recipe"] = "explica datasets write-blocks DIR (stages/blocks/blocks_paper_sets.hpp)";
  manifest["domain"] = "domain.pddl";
  manifest["labeler"] = "blocks-uniform-cost";
  manifest["heavy_lift_cost"] = "per problem in layout; light blocks cost 1 to lift, put-down and stack 1, declare-tower 0";
  formats::Json problems = formats::Json::array();
  for (const auto& p : sets) {
    const std::string stem = p.split + "/" + p.problem_id;
    write_text(fs::path(directory) / (stem + ".pddl"), stages::blocks::problem_pddl(p.layout, p.problem_id));
    std::string plan_text;
    for (const auto& action : p.cost_optimal.actions) plan_text += action + "\n";
    plan_text += "; cost = " + std::to_string(p.cost_optimal.cost) + " (general cost)\n";
    write_text(fs::path(directory) / (stem + ".opt.plan"), plan_text);
    formats::Json entry;
    entry["problem_id"] = p.problem_id;
    entry["split"] = p.split;
    entry["problem"] = stem + ".pddl";
    entry["cost_optimal_plan"] = stem + ".opt.plan";
    entry["tower_height"] = p.layout.tower_height;
    entry["blocks"] = p.layout.block_count();
    entry["optimal_cost"] = p.comparison.optimal_cost;
    entry["cost_optimal_plan_length"] = p.comparison.optimal_cost_plan_length;
    entry["uniform_optimal_length"] = p.comparison.uniform_optimal_length;
    entry["cost_optimal_is_less_explicable"] = p.comparison.cost_optimal_is_less_explicable();
    entry["generator_seed"] = p.generator_seed;
    entry["generator_index"] = p.generator_index;
    entry["generator"] = formats::Json::parse(p.generator.to_json());
    entry["layout"] = formats::Json::parse(stages::blocks::layout_to_json(p.layout));
    problems.push_back(std::move(entry));
  }
  // One problem a line: the manifest stays readable and its diffs small.
  std::string text = manifest.dump(2);
  text.erase(text.rfind('}'));
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  text += ",\n  \"problems\": [\n";
  for (std::size_t k = 0; k < problems.size(); ++k)
    text += "    " + problems[k].dump() + (k + 1 < problems.size() ? ",\n" : "\n");
  text += "  ]\n}\n";
  write_text(fs::path(directory) / "manifest.json", text);
  fmt::print("{}: {} problems written with manifest.json\n", directory, sets.size());
  return kExitOk;
}

const CommandRegistration registration(35, [](CLI::App& app, int& exit_code) {
  // measure
  auto m = std::make_shared<MeasureArguments>();
  auto* measure_cmd = app.add_subcommand(
      "measure",
      "Print θ (explicability) and β (predictability) of labeled plans, one JSON line per plan: "
      "{\"plan_id\": ..., \"theta\": ..., \"beta\": ...}");
  measure_cmd->add_option("LABELS", m->labels,
                          "label file: JSON Lines (one plan a line), CSV (plan_id,step,current,next), "
                          "or a record file of LabeledPlan records (*.rec)")
      ->required();
  measure_cmd->add_option("--format", m->format, "input format jsonl|csv (default: from the extension)");
  measure_cmd->add_option("--print", m->print, "output: jsonl (default) or csv (plan_id,theta,beta)");
  measure_cmd->add_option("--explicability", m->explicability, "F_θ: eq6 (the paper's Eq. 6, default)");
  measure_cmd->add_option("--predictability", m->predictability, "F_β: eq7 (the paper's Eq. 7, default) or eq7-sets (Eq. 7 where a set label serves each of its tasks)");
  on_run(measure_cmd, exit_code, [m] { return measure(*m); });

  // generate
  auto g = std::make_shared<GenerateArguments>();
  auto* generate_cmd = app.add_subcommand(
      "generate", "Draw random rover or heavy-blocks problems (Problem records), or emit the committed blocks sets");
  generate_cmd->add_option("--domain", g->parameters.domain, "rover (default) or blocks")
      ->check(generate_check("domain", "--domain"));
  generate_cmd->add_option("--count", g->parameters.count, "number of problems (default 100)")
      ->check(generate_check("count", "--count"));
  generate_cmd->add_option("--seed", g->parameters.seed, "seed: same seed and parameters, same bytes (default 1)")
      ->check(generate_check("seed", "--seed"));
  generate_cmd->add_option("--first-index", g->parameters.first_index, "index of the first problem (default 0)")
      ->check(generate_check("first_index", "--first-index"));
  generate_cmd->add_option("-o,--output", g->output, "output record file of Problem records")
      ->required()
      ->check(output_folder_exists("-o"));
  generate_cmd->add_option("--grid", g->grid, "rover: grid WxH (default 4x4)");
  generate_cmd->add_option("--resources", g->resources, "rover: |RE| range, N or MIN-MAX (default 1-3; raised to |ST|)");
  generate_cmd->add_option("--storage", g->storage, "rover: |ST| range (default 1-3)");
  generate_cmd->add_option("--observations", g->observations, "rover: |OB| range (default 1-3)");
  generate_cmd->add_option("--max-hidden", g->max_hidden, "rover: hidden goals uniform in 1..K (default 3)")
      ->check(generate_check("max_hidden", "--max-hidden"));
  generate_cmd->add_option("--hidden", g->hidden, "rover: hidden-goal range MIN-MAX (overrides --max-hidden)");
  generate_cmd->add_option("--variants-per-layout", g->parameters.rover.variants_per_layout,
                           "rover: problems sharing one public goal G, differing in hidden goals (default 1)")
      ->check(generate_check("variants_per_layout", "--variants-per-layout"));
  generate_cmd->add_option("--tower-height", g->tower_height, "blocks: tower height range (default 3)");
  generate_cmd->add_option("--extra-blocks", g->extra_blocks, "blocks: blocks beyond the tower height (default 0-2)");
  generate_cmd->add_option("--heavy", g->heavy, "blocks: number of heavy blocks (default 1-2)");
  generate_cmd->add_option("--heavy-cost", g->parameters.blocks.heavy_lift_cost,
                           "blocks: cost of lifting a heavy block (light: 1; default 4)")
      ->check(generate_check("heavy_lift_cost", "--heavy-cost"));
  generate_cmd->add_option("--from-manifest", g->manifest,
                           "blocks: emit the problems of a manifest (datasets/blocks/manifest.json) instead of drawing");
  generate_cmd->add_option("--split", g->split, "with --from-manifest: only this split (train or test)")
      ->check(generate_check("split", "--split"));
  on_run(generate_cmd, exit_code, [g] { return generate(*g); });

  // label
  auto labeler = std::make_shared<std::string>("rover-oracle");
  auto plans_path = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto* label_cmd = app.add_subcommand("label", "Label plans with a ground-truth labeler (LabeledPlan records)");
  label_cmd->add_option("PLANS", *plans_path, "record file of Plan records")->required();
  label_cmd->add_option("--labeler", *labeler, "rover-oracle (default), rover-multilabel (sets where a move serves two tasks), blocks-uniform-cost, causal (any domain, from causal links) or panel (the default simulated panel)");
  label_cmd->add_option("-o,--output", *output, "output record file of LabeledPlan records")
      ->required()
      ->check(output_folder_exists("-o"));
  on_run(label_cmd, exit_code, [labeler, plans_path, output] {
    stages::LabelParameters parameters;
    parameters.labeler = *labeler;
    if (parameters.labeler.rfind("import:", 0) == 0) throw InputError("use 'explica labels import' for human labels");
    return run_label_stage(*plans_path, parameters, *output);
  });

  // labels export | import
  auto* labels_cmd = app.add_subcommand("labels", "Human label files: export labeled plans, import annotators' labels");
  labels_cmd->require_subcommand(1);
  auto in = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto* export_cmd = labels_cmd->add_subcommand(
      "export", "Write the labels of LabeledPlan records as JSON Lines or CSV (the documented exchange formats)");
  export_cmd->add_option("LABELED", *in, "record file of LabeledPlan records")->required();
  export_cmd->add_option("-o,--output", *out, "label file (default: stdout); .csv gives CSV, else JSON Lines")
      ->check(output_folder_exists("-o"));
  export_cmd->add_option("--format", *format, "jsonl|csv (default: from the output's extension)");
  on_run(export_cmd, exit_code, [in, out, format] { return labels_export(*in, *out, *format); });

  auto labels_file = std::make_shared<std::string>();
  auto skip = std::make_shared<bool>(false);
  auto* import_cmd = labels_cmd->add_subcommand(
      "import", "Attach annotators' labels (matched by plan_id) to Plan records, giving LabeledPlan records");
  import_cmd->add_option("PLANS", *in, "record file of Plan records")->required();
  import_cmd->add_option("LABELS", *labels_file, "label file, JSON Lines or CSV")->required();
  import_cmd->add_option("--format", *format, "jsonl|csv (default: from the extension)");
  import_cmd->add_flag("--skip-unlabeled", *skip, "drop plans the file has no labels for (default: an error)");
  import_cmd->add_option("-o,--output", *out, "output record file of LabeledPlan records")
      ->required()
      ->check(output_folder_exists("-o"));
  auto tasks_file = std::make_shared<std::string>();
  import_cmd->add_option("--tasks", *tasks_file,
                         "tasks file (`task NAME: PREDICATE [ARG ...]` lines, docs/own-domain.md) whose tasks the labels "
                         "may name; attached to the output records (default: the plans' own task sets)");
  on_run(import_cmd, exit_code, [in, labels_file, format, skip, out, tasks_file] {
    stages::LabelParameters parameters;
    parameters.labeler = "import:" + fs::path(*labels_file).filename().string();
    // A label may name only a task of the domain's set: the tasks file given, else the union of
    // the plans' task sets (stages/task_set.hpp), checked as the file is read so the error names
    // FILE:LINE.
    std::set<std::string> tasks;
    if (!tasks_file->empty()) {
      parameters.tasks = pipelines::read_tasks_file(*tasks_file);
      parameters.tasks_source = *tasks_file;
    }
    {
      formats::RecordFileSource<formats::Plan> source(*in);
      formats::Plan plan;
      try {
        while (source.next(plan)) {
          if (plan.status != "solved") continue;
          // A template task (DELIVER-$1) has the tasks of each plan's public goal.
          if (!parameters.tasks.empty()) stages::attach_task_set(plan.problem, parameters.tasks, *tasks_file);
          const auto set = stages::task_set_of(plan.problem);
          tasks.insert(set.names.begin(), set.names.end());
        }
      } catch (const std::invalid_argument& e) {
        throw InputError(*in + ": " + e.what());
      }
    }
    parameters.imported = label_map(read_labels(*labels_file, *format, &tasks));
    parameters.skip_plans_without_imported_labels = *skip;
    return run_label_stage(*in, parameters, *out);
  });

  // datasets write-blocks
  auto* datasets_cmd = app.add_subcommand("datasets", "Committed data sets");
  datasets_cmd->require_subcommand(1);
  auto directory = std::make_shared<std::string>();
  auto* blocks_cmd = datasets_cmd->add_subcommand(
      "write-blocks",
      "Write the heavy-blocks sets (23 training problems of height 3, 8 test problems of heights 3-5), their "
      "cost-optimal plans and manifest.json into DIR (what datasets/blocks holds)");
  blocks_cmd->add_option("DIR", *directory, "output directory")->required();
  on_run(blocks_cmd, exit_code, [directory] { return write_blocks_sets(*directory); });
});

}  // namespace
}  // namespace explica::cli
