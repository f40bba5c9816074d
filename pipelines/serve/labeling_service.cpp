// The labeling rules and state of `explica serve` (labeling_service.hpp).
#include "pipelines/serve/labeling_service.hpp"

#include <algorithm>

#include "formats/json_fields.hpp"
#include "formats/label_files.hpp"
#include "formats/text_file.hpp"
#include "planner/validator.hpp"
#include "stages/explanation.hpp"
#include "stages/solve.hpp"

namespace explica::pipelines::serve {
namespace {

using formats::Json;

std::string task_list(const std::vector<std::string>& tasks) {
  std::string text;
  for (const auto& t : tasks) text += (text.empty() ? "" : ", ") + t;
  return text;
}

Json step_json(const StepEntry& s) {
  if (!s.given) return nullptr;
  return {{"current", s.current}, {"next", s.next}};
}

}  // namespace

std::filesystem::path journal_path_for(const std::filesystem::path& labels) {
  return labels.string() + ".journal";
}

LabelingService::LabelingService(std::vector<formats::Plan> plans, ServiceOptions options)
    : options_(std::move(options)) {
  std::vector<formats::Plan> solved;  // for another order than file, which featurizes them
  for (auto& plan : plans) {
    if (plan.status != "solved") continue;
    if (index_.count(plan.plan_id)) throw std::invalid_argument("plan_id '" + plan.plan_id + "' appears twice");
    PlanEntry e;
    e.plan_id = plan.plan_id;
    e.steps = plan.actions.size() + 1;
    bool label_sets = false;
    e.tasks = domain_tasks(plan, options_.tasks, options_.label_sets, &label_sets);
    e.task_set = {e.tasks.begin(), e.tasks.end()};
    e.view = plan_view(plan, e.tasks, options_.view, label_sets).dump();
    e.problem = plan.problem;
    e.actions = plan.actions;
    index_[e.plan_id] = plans_.size();
    plans_.push_back(std::move(e));
    if (options_.order.kind != OrderKind::file) solved.push_back(std::move(plan));
  }
  if (plans_.empty()) throw std::invalid_argument("no solved plans to label");
  given_count_.assign(plans_.size(), 0);
  if (options_.order.kind != OrderKind::file)
    order_ = std::make_unique<PlanOrder>(solved, options_.order, options_.model, options_.templates, options_.scheme,
                                         [this](const ModelVersion& v) { journal_model(v); });

  // Both files checked before either is created: a label file that is a FIFO or a folder leaves
  // no journal behind.
  const auto journal_path = journal_path_for(options_.labels);
  for (const auto& path : {options_.labels, journal_path}) {
    std::error_code missing;
    if (!std::filesystem::exists(std::filesystem::symlink_status(path, missing))) continue;
    if (const auto why = formats::unreadable_entry(path.string(), "label file"))
      throw std::runtime_error(path.string() + ": " + why->reason);
  }
  std::vector<std::string> lines;
  journal_ = std::make_unique<AppendOnlyFile>(journal_path, lines);
  if (!journal_->warning().empty()) warnings_.push_back(journal_->warning());
  std::vector<JournalEvent> finishes;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].empty()) continue;
    const JournalEvent e = parse_journal_line(lines[k], journal_path.string(), k + 1);
    if (e.event != "join" && e.event != "model" && !index_.count(e.plan_id))
      throw std::invalid_argument(journal_path.string() + ":" + std::to_string(k + 1) + ": plan '" + e.plan_id +
                                  "' is not among the plans served: this journal belongs to another plan file");
    apply(e);
    if (e.event == "finish") finishes.push_back(e);
  }

  label_file_ = std::make_unique<AppendOnlyFile>(options_.labels, lines);
  if (!label_file_->warning().empty()) warnings_.push_back(label_file_->warning());
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (lines[k].empty()) continue;
    const std::string where = options_.labels.string() + ":" + std::to_string(k + 1) + ": ";
    try {
      const Json line = formats::parse_ordered_json_text(lines[k], where);
      in_label_file_.insert(formats::JsonFields<Json>(line, where).string("plan_id"));
    } catch (const formats::JsonFieldError& ex) {
      throw std::invalid_argument(std::string(ex.what()) + " (not a label line)");
    }
  }
  // A finish the journal holds but the label file does not: the server died between the two.
  for (const auto& e : finishes)
    if (!in_label_file_.count(e.plan_id)) {
      label_file_->append(label_file_line(e.annotator, entry(e.plan_id)));
      in_label_file_.insert(e.plan_id);
    }
  if (order_) order_->start(last_model_version_);
}

LabelingService::~LabelingService() { order_.reset(); }  // its thread stops before the members it writes

void LabelingService::journal_model(const ModelVersion& v) {
  std::lock_guard lock(mutex_);
  JournalEvent e{"model", "", "", "", 0, {}, {}, Json::object()};
  if (v.error.empty()) {
    e.details = {{"version", v.version}, {"sequences", v.sequences}, {"plans", v.plans}};
    last_model_version_ = std::max(last_model_version_, v.version);
  } else {
    e.details = {{"error", v.error}};
  }
  try {
    journal_->append(journal_line(e).dump(-1, ' ', false, Json::error_handler_t::replace));
  } catch (const std::runtime_error&) {
    // The journal cannot be written: the next request that writes fails and says so (500);
    // this note is what is lost, never a label.
  }
}

std::vector<formats::StepLabel> LabelingService::step_labels(const std::string& annotator,
                                                             const std::string& plan_id) const {
  std::vector<formats::StepLabel> labels;
  for (const auto& s : annotations_.at(plan_id).at(annotator)) labels.push_back({s.current, s.next});
  return labels;
}

bool LabelingService::given_to(const std::string& annotator, std::size_t index) const {
  const auto it = given_.find(annotator);
  return it != given_.end() && std::find(it->second.begin(), it->second.end(), index) != it->second.end();
}

void LabelingService::require_given(const std::string& annotator, std::size_t index) const {
  if (!order_ || given_to(annotator, index)) return;
  throw ServiceError(409, "plan " + std::to_string(index + 1) + " was not given to you: with --order " +
                              order_kind_name(options_.order.kind) + " the server chooses each annotator's next plan");
}

std::size_t LabelingService::assign_next(const std::string& annotator) {
  auto& mine = given_[annotator];
  for (const std::size_t k : mine)
    if (!finished(annotator, plans_[k].plan_id)) return k;
  std::vector<char> eligible(plans_.size(), 0);
  for (std::size_t k = 0; k < plans_.size(); ++k)
    eligible[k] = given_count_[k] < options_.order.overlap && !given_to(annotator, k);
  const auto choice = order_->choose(eligible);
  if (!choice) return plans_.size();
  JournalEvent e{"assign", annotator, "", plans_[choice->plan].plan_id, 0, {}, {}, Json::object()};
  if (options_.order.kind == OrderKind::random) {
    e.details = {{"order", "random"}, {"strategy", "random"}, {"position", static_cast<std::uint64_t>(choice->score)},
                 {"seed", options_.order.seed}};
  } else {
    e.details = {{"order", order_kind_name(options_.order.kind)}, {"strategy", choice->strategy},
                 {"score", choice->score}, {"uncertainty", choice->uncertainty}, {"density", choice->density},
                 {"model_version", choice->model_version}};
  }
  journal_->append(journal_line(e).dump());
  apply(e);
  return choice->plan;
}

const LabelingService::PlanEntry& LabelingService::entry(const std::string& plan_id) const {
  const auto it = index_.find(plan_id);
  if (it == index_.end()) throw ServiceError(404, "no plan '" + plan_id + "' is served");
  return plans_[it->second];
}

void LabelingService::apply(const JournalEvent& e) {
  if (e.event == "join") {
    annotators_.add(e.annotator, e.token_digest);
  } else if (e.event == "label") {
    auto& steps = annotations_[e.plan_id][e.annotator];
    steps.resize(entry(e.plan_id).steps);
    if (e.step >= steps.size()) return;
    steps[e.step] = StepEntry{true, e.current, e.next};
  } else if (e.event == "finish") {
    if (order_ && !finished(e.annotator, e.plan_id)) {
      const auto a = annotations_.find(e.plan_id);
      if (a != annotations_.end() && a->second.count(e.annotator)) order_->add_labels(index_.at(e.plan_id), step_labels(e.annotator, e.plan_id));
    }
    finished_[e.annotator].insert(e.plan_id);
  } else if (e.event == "assign") {
    const std::size_t k = index_.at(e.plan_id);
    if (!given_to(e.annotator, k)) {
      given_[e.annotator].push_back(k);
      ++given_count_[k];
    }
  } else if (e.event == "model") {
    if (e.details.is_object() && e.details.contains("version"))
      last_model_version_ = std::max(last_model_version_, e.details.at("version").get<std::uint64_t>());
  }
}

bool LabelingService::finished(const std::string& annotator, const std::string& plan_id) const {
  const auto it = finished_.find(annotator);
  return it != finished_.end() && it->second.count(plan_id);
}

Json LabelingService::agreement_json(const Agreement& a) const {
  return {{"compared", a.compared},
          {"agreed", a.agreed},
          {"plans", a.plans},
          {"rate", a.defined() ? Json(a.rate()) : Json(nullptr)}};
}

std::string LabelingService::label_file_line(const std::string& annotator, const PlanEntry& plan) const {
  formats::PlanLabels labels{plan.plan_id, {}};
  const auto& steps = annotations_.at(plan.plan_id).at(annotator);
  for (const auto& s : steps) labels.labels.push_back({s.current, s.next});
  Json line = Json::parse(formats::label_json_line(labels));
  line["annotator"] = annotator;  // ignored by `explica labels import`; says who
  return line.dump();
}

std::string LabelingService::explanation(const std::string& annotator, std::size_t index) const {
  const PlanEntry* plan = nullptr;
  {
    std::lock_guard lock(mutex_);
    if (index >= plans_.size())
      throw ServiceError(404, "no plan " + std::to_string(index) + " (0 .. " + std::to_string(plans_.size() - 1) + ")");
    plan = &plans_[index];
    if (!finished(annotator, plan->plan_id))
      throw ServiceError(409, "finish plan '" + plan->plan_id + "' first: its explanation is shown once your labels are final");
  }
  // Plans are immutable once loaded and the model is read-only: no lock while explaining.
  const planner::Task task = stages::load_problem_task(plan->problem);
  const planner::PlanValidation v = planner::validate_plan(task, plan->actions);
  // Every step must apply; the goal may be unmet (a plan made for the public goal G only).
  if (v.failing_step) throw ServiceError(500, "plan '" + plan->plan_id + "' does not apply to its problem: " + v.reason);
  // G as the pipeline featurized it (Problem.public_goal), else the problem's whole goal.
  const std::vector<std::string> goal =
      plan->problem.public_goal.empty() ? stages::public_goal_atoms(task, {}) : plan->problem.public_goal;
  std::optional<stages::ExplanationModel> model;
  if (options_.model) model = stages::ExplanationModel{options_.model.get(), options_.templates, options_.scheme};
  const stages::PlanExplanation e = stages::explain_plan(task, v.operators, goal, model ? &*model : nullptr);
  return Json{{"plan_id", plan->plan_id}, {"explanation", stages::explanation_json(e)}}.dump();
}

Json LabelingService::join(const std::string& annotator) {
  std::lock_guard lock(mutex_);
  if (const auto problem = annotator_id_problem(annotator); !problem.empty()) throw ServiceError(400, problem);
  if (annotators_.has(annotator))
    throw ServiceError(409, "annotator '" + annotator +
                                "' has already joined; resume in the browser you joined with, or choose another id");
  const std::string token = new_token();
  JournalEvent e{"join", annotator, token_digest(token), "", 0, {}, {}};
  journal_->append(journal_line(e).dump());
  apply(e);
  return {{"annotator", annotator}, {"token", token}};
}

std::string LabelingService::authenticate(const std::string& token) const {
  std::lock_guard lock(mutex_);
  const auto who = annotators_.who(token);
  if (!who) throw ServiceError(401, "unknown or missing token: join first");
  return *who;
}

Json LabelingService::session(const std::string& annotator) {
  std::lock_guard lock(mutex_);
  if (order_) {
    const std::size_t plan = assign_next(annotator);
    std::size_t step = 0, done = 0;
    for (const std::size_t k : given_[annotator]) done += finished(annotator, plans_[k].plan_id);
    if (plan < plans_.size()) {
      const auto a = annotations_.find(plans_[plan].plan_id);
      if (a != annotations_.end() && a->second.count(annotator)) {
        const auto& steps = a->second.at(annotator);
        while (step < steps.size() && steps[step].given) ++step;
        if (step == steps.size()) step = steps.size() - 1;
      }
    }
    return {{"annotator", annotator},
            {"plans", plans_.size()},
            {"finished", done},
            {"position", {{"plan", plan}, {"step", step}}},
            {"agreement", agreement_json(agreement_of(annotator, annotations_))},
            {"order", order_kind_name(options_.order.kind)},
            {"given", given_[annotator].size()}};
  }
  std::size_t plan = plans_.size(), step = 0, done = 0;
  for (std::size_t k = 0; k < plans_.size(); ++k) {
    if (finished(annotator, plans_[k].plan_id)) {
      ++done;
      continue;
    }
    if (plan != plans_.size()) continue;
    plan = k;
    const auto a = annotations_.find(plans_[k].plan_id);
    if (a != annotations_.end() && a->second.count(annotator)) {
      const auto& steps = a->second.at(annotator);
      while (step < steps.size() && steps[step].given) ++step;
      if (step == steps.size()) step = steps.size() - 1;  // all labeled, not yet finished
    }
  }
  return {{"annotator", annotator},
          {"plans", plans_.size()},
          {"finished", done},
          {"position", {{"plan", plan}, {"step", step}}},
          {"agreement", agreement_json(agreement_of(annotator, annotations_))}};
}

std::string LabelingService::plan(const std::string& annotator, std::size_t index) const {
  std::lock_guard lock(mutex_);
  if (index >= plans_.size())
    throw ServiceError(404, "plan " + std::to_string(index + 1) + " does not exist (there are " +
                                std::to_string(plans_.size()) + ")");
  require_given(annotator, index);
  const PlanEntry& p = plans_[index];
  Json labels = Json::array();
  Agreement a;
  const auto it = annotations_.find(p.plan_id);
  for (std::size_t i = 0; i < p.steps; ++i) {
    const StepEntry* s = nullptr;
    if (it != annotations_.end() && it->second.count(annotator)) s = &it->second.at(annotator)[i];
    labels.push_back(s ? step_json(*s) : Json(nullptr));
  }
  if (it != annotations_.end()) a = plan_agreement(annotator, it->second);
  Json head = {{"index", index},
               {"count", plans_.size()},
               {"finished", finished(annotator, p.plan_id)},
               {"labels", std::move(labels)},
               {"plan_agreement", agreement_json(a)}};
  if (order_) {  // the page says "plan k" of the annotator's own sequence
    const auto& mine = given_.at(annotator);
    const auto at = std::find(mine.begin(), mine.end(), index) - mine.begin();
    head["order"] = {{"kind", order_kind_name(options_.order.kind)}, {"position", at + 1}};
  }
  std::string text = head.dump();
  text.pop_back();  // '}'
  return text + ",\"view\":" + p.view + "}";
}

Json LabelingService::label(const std::string& annotator, const std::string& plan_id, std::size_t step,
                            const std::vector<std::string>& current, const std::vector<std::string>& next) {
  std::lock_guard lock(mutex_);
  const PlanEntry& p = entry(plan_id);
  if (step >= p.steps)
    throw ServiceError(400, "step " + std::to_string(step) + " is past the plan's end (steps 0.." +
                                std::to_string(p.steps - 1) + ")");
  if (finished(annotator, plan_id)) throw ServiceError(409, "plan '" + plan_id + "' is finished: its labels are final");
  require_given(annotator, index_.at(plan_id));
  auto check = [&](const std::vector<std::string>& label, const char* which) {
    std::set<std::string> seen;
    for (const auto& task : label) {
      if (!p.task_set.count(task))
        throw ServiceError(400, std::string(which) + " label: '" + task + "' is not one of the domain's tasks (" +
                                    task_list(p.tasks) + "; an empty list is ∅)");
      if (!seen.insert(task).second) throw ServiceError(400, std::string(which) + " label names '" + task + "' twice");
    }
  };
  if (step == 0) {
    if (current != std::vector<std::string>{"START"})
      throw ServiceError(400, "step 0 is a_0, the plan's start: its current label is [\"START\"]");
  } else {
    check(current, "current");
  }
  check(next, "next");
  JournalEvent e{"label", annotator, "", plan_id, step, current, next};
  journal_->append(journal_line(e).dump());
  apply(e);
  return {{"saved", true},
          {"plan_id", plan_id},
          {"step", step},
          {"plan_agreement", agreement_json(plan_agreement(annotator, annotations_.at(plan_id)))},
          {"agreement", agreement_json(agreement_of(annotator, annotations_))}};
}

Json LabelingService::finish(const std::string& annotator, const std::string& plan_id) {
  std::lock_guard lock(mutex_);
  const PlanEntry& p = entry(plan_id);
  std::size_t next_index = index_.at(plan_id) + 1;
  require_given(annotator, index_.at(plan_id));
  if (!finished(annotator, plan_id)) {
    const auto a = annotations_.find(plan_id);
    for (std::size_t i = 0; i < p.steps; ++i)
      if (a == annotations_.end() || !a->second.count(annotator) || !a->second.at(annotator)[i].given)
        throw ServiceError(400, "step " + std::to_string(i) + " of plan '" + plan_id + "' has no label yet");
    JournalEvent e{"finish", annotator, "", plan_id, 0, {}, {}};
    journal_->append(journal_line(e).dump());
    apply(e);
    if (!in_label_file_.count(plan_id)) {
      label_file_->append(label_file_line(annotator, p));
      in_label_file_.insert(plan_id);
    }
  }
  if (order_) next_index = assign_next(annotator);
  return {{"finished", true}, {"plan_id", plan_id}, {"next_plan", next_index}};
}

Json LabelingService::summary(const std::string& annotator) const {
  std::lock_guard lock(mutex_);
  Json rows = Json::array();
  std::size_t done = 0;
  std::vector<std::size_t> shown;  // file order: every plan; another: the annotator's, as given
  if (!order_) {
    for (std::size_t k = 0; k < plans_.size(); ++k) shown.push_back(k);
  } else if (const auto it = given_.find(annotator); it != given_.end()) {
    shown = it->second;
  }
  for (const std::size_t k : shown) {
    const auto& p = plans_[k];
    std::size_t labeled = 0, others = 0;
    Agreement a;
    const auto it = annotations_.find(p.plan_id);
    if (it != annotations_.end()) {
      if (it->second.count(annotator))
        for (const auto& s : it->second.at(annotator)) labeled += s.given;
      others = it->second.size() - it->second.count(annotator);
      a = plan_agreement(annotator, it->second);
    }
    const bool fin = finished(annotator, p.plan_id);
    done += fin;
    rows.push_back({{"index", k},
                    {"plan_id", p.plan_id},
                    {"steps", p.steps},
                    {"labeled", labeled},
                    {"finished", fin},
                    {"other_annotators", others},
                    {"agreement", agreement_json(a)}});
  }
  return {{"annotator", annotator},
          {"plans", plans_.size()},
          {"finished", done},
          {"agreement", agreement_json(agreement_of(annotator, annotations_))},
          {"rows", std::move(rows)}};
}

std::string LabelingService::export_labels(const std::string& annotator) const {
  std::lock_guard lock(mutex_);
  std::string text;
  for (const auto& p : plans_)
    if (finished(annotator, p.plan_id)) text += label_file_line(annotator, p) + "\n";
  return text;
}

}  // namespace explica::pipelines::serve
