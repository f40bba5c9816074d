// explica serve (pipelines/serve/): the labeling server as an annotator and a researcher meet
// it.  HTTP on 127.0.0.1 with an ephemeral port; tokens keep annotators apart; a label that is
// not one of the domain's tasks is refused with a message; the journal survives SIGKILL and the
// label file is what `explica labels import` reads; the generic view works for a PDDL domain
// explica knows nothing about.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <thread>

#include "formats/label_files.hpp"
#include "formats/record_file_stream.hpp"
#include "pipelines/serve/http_server.hpp"
#include "pipelines/serve/labeling_service.hpp"
#include "planner/planner.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"

extern char** environ;

namespace explica::pipelines::serve {
namespace {

namespace fs = std::filesystem;
using formats::Json;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Two small rover plans, made the way a user makes them.
std::vector<formats::Plan> rover_plans(const fs::path& folder) {
  const auto problems = (folder / "problems.rec").string(), plans = (folder / "plans.rec").string();
  EXPECT_EQ(test::run_explica("generate --count 2 --seed 5 -o " + problems).exit_code, 0);
  EXPECT_EQ(test::run_explica("stage solve --in problems=" + problems + " -o " + plans + " -p search=ff -p threads=1")
                .exit_code,
            0);
  std::vector<formats::Plan> out;
  formats::RecordFileSource<formats::Plan> source(plans);
  formats::Plan p;
  while (source.next(p)) out.push_back(p);
  return out;
}

// A LabelServer on 127.0.0.1, any free port, in a thread.
class RunningServer {
 public:
  explicit RunningServer(LabelingService& service) : server_(service) {
    port_ = server_.bind("127.0.0.1", 0);
    thread_ = std::thread([this] { server_.run(); });
  }
  ~RunningServer() {
    server_.stop();
    thread_.join();
  }
  int port() const { return port_; }

 private:
  LabelServer server_;
  int port_ = 0;
  std::thread thread_;
};

httplib::Headers bearer(const std::string& token) { return {{"Authorization", "Bearer " + token}}; }

std::string join(httplib::Client& client, const std::string& who) {
  const auto res = client.Post("/api/join", Json{{"annotator", who}}.dump(), "application/json");
  EXPECT_TRUE(res && res->status == 200) << (res ? res->body : "no answer");
  return res ? Json::parse(res->body).value("token", "") : "";
}

httplib::Result put_label(httplib::Client& client, const std::string& token, const std::string& plan_id,
                          std::size_t step, Json current, Json next) {
  return client.Put("/api/labels", bearer(token),
                    Json{{"plan_id", plan_id}, {"step", step}, {"current", current}, {"next", next}}.dump(),
                    "application/json");
}

class ServeTest : public ::testing::Test {
 protected:
  test::ScratchDirectory scratch{"explica-serve"};
  ServiceOptions options() const { return {scratch.path() / "labels.jsonl", {}, ViewKind::automatic}; }
};

TEST_F(ServeTest, ServesThePageAndTheApiOnLoopbackWithAnEphemeralPort) {
  LabelingService service(rover_plans(scratch.path()), options());
  RunningServer server(service);
  ASSERT_GT(server.port(), 0);
  httplib::Client client("127.0.0.1", server.port());
  const auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<!doctype html>"), std::string::npos);
  EXPECT_NE(page->body.find("aria-label"), std::string::npos);
  for (const char* asset : {"/app.js", "/style.css"}) {
    const auto res = client.Get(asset);
    ASSERT_TRUE(res) << asset;
    EXPECT_EQ(res->status, 200) << asset;
    EXPECT_GT(res->body.size(), 1000u) << asset;
  }
  EXPECT_EQ(client.Get("/nothing-here")->status, 404);
  const auto health = client.Get("/api/health");
  EXPECT_EQ(Json::parse(health->body).at("plans"), 2);
}

TEST_F(ServeTest, TokensKeepAnnotatorsApart) {
  const auto plans = rover_plans(scratch.path());
  LabelingService service(plans, options());
  RunningServer server(service);
  httplib::Client client("127.0.0.1", server.port());
  const std::string alice = join(client, "alice"), bob = join(client, "bob");
  ASSERT_EQ(alice.size(), 32u);
  EXPECT_NE(alice, bob);
  // The id is taken: nobody else can join as alice and so obtain a token for her labels.
  const auto again = client.Post("/api/join", R"({"annotator":"alice"})", "application/json");
  EXPECT_EQ(again->status, 409);
  EXPECT_NE(again->body.find("already joined"), std::string::npos);
  EXPECT_EQ(client.Post("/api/join", R"({"annotator":"a b"})", "application/json")->status, 400);
  // No token, a wrong token: refused, nothing written.
  const std::string& id = plans[0].plan_id;
  EXPECT_EQ(put_label(client, "", id, 0, {"START"}, {"COLLECT"})->status, 401);
  EXPECT_EQ(put_label(client, std::string(32, 'f'), id, 0, {"START"}, {"COLLECT"})->status, 401);
  EXPECT_EQ(client.Get("/api/session")->status, 401);
  // Bob's label goes to bob; alice's view of the plan is untouched.
  ASSERT_EQ(put_label(client, bob, id, 0, {"START"}, {"OBSERVE"})->status, 200);
  const auto alice_plan = Json::parse(client.Get("/api/plans/0", bearer(alice))->body);
  EXPECT_TRUE(alice_plan.at("labels").at(0).is_null());
  const auto bob_plan = Json::parse(client.Get("/api/plans/0", bearer(bob))->body);
  EXPECT_EQ(bob_plan.at("labels").at(0).at("next"), Json({"OBSERVE"}));
  // The journal names who gave each label, and keeps no token.
  const std::string journal = read_text(journal_path_for(options().labels));
  EXPECT_NE(journal.find(R"("event":"label","annotator":"bob")"), std::string::npos);
  EXPECT_EQ(journal.find(bob), std::string::npos);
  EXPECT_EQ(journal.find(alice), std::string::npos);
}

TEST_F(ServeTest, ALabelThatIsNotADomainTaskIsRefusedWithAMessage) {
  const auto plans = rover_plans(scratch.path());
  LabelingService service(plans, options());
  RunningServer server(service);
  httplib::Client client("127.0.0.1", server.port());
  const std::string token = join(client, "ann");
  const std::string& id = plans[0].plan_id;
  auto res = put_label(client, token, id, 1, {"FLY"}, Json::array());
  ASSERT_EQ(res->status, 400);
  EXPECT_EQ(Json::parse(res->body).at("error"),
            "current label: 'FLY' is not one of the domain's tasks (COLLECT, STORE, OBSERVE; an empty list is ∅)");
  res = put_label(client, token, id, 0, {"COLLECT"}, {"COLLECT"});
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(res->body.find("[\\\"START\\\"]"), std::string::npos) << res->body;
  res = put_label(client, token, id, plans[0].actions.size() + 1, Json::array(), Json::array());
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(res->body.find("past the plan's end"), std::string::npos);
  EXPECT_EQ(put_label(client, token, "no-such-plan", 0, {"START"}, Json::array())->status, 404);
  res = client.Put("/api/labels", bearer(token), "not json", "application/json");
  EXPECT_EQ(res->status, 400);
  // Finishing needs every step labeled.
  res = client.Post("/api/finish", bearer(token), Json{{"plan_id", id}}.dump(), "application/json");
  EXPECT_EQ(res->status, 400);
  EXPECT_NE(res->body.find("step 0 of plan"), std::string::npos);
  // Nothing refused reached the journal.
  EXPECT_EQ(read_text(journal_path_for(options().labels)).find("\"label\""), std::string::npos);
}

// `explica serve` as a process: label, SIGKILL, restart, resume, finish, import.
class ServeProcess {
 public:
  ServeProcess(const fs::path& folder, const std::string& plans, const std::string& labels, int port = 0)
      : err_(folder / ("serve-" + std::to_string(++starts_) + ".err")) {
    const std::string command = std::string(EXPLICA_BINARY) + " serve --plans " + plans + " --labels " + labels +
                                " --port " + std::to_string(port) + " 2>" + err_.string();
    const char* argv[] = {"/bin/sh", "-c", nullptr, nullptr};
    const std::string exec = "exec " + command;
    argv[2] = exec.c_str();
    EXPECT_EQ(::posix_spawn(&pid_, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
    const std::regex address(R"(http://127\.0\.0\.1:(\d+)/)");
    for (int k = 0; k < 200 && port_ == 0; ++k) {
      std::smatch m;
      const std::string text = read_text(err_);
      if (std::regex_search(text, m, address)) port_ = std::stoi(m[1].str());
      else std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_GT(port_, 0) << read_text(err_);
  }
  ~ServeProcess() { kill9(); }
  void kill9() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  int port() const { return port_; }

 private:
  static inline int starts_ = 0;
  fs::path err_;
  pid_t pid_ = -1;
  int port_ = 0;
};

TEST_F(ServeTest, NothingAcknowledgedIsLostToSigkill) {
  const auto plans = rover_plans(scratch.path());
  const std::string plan_file = (scratch.path() / "plans.rec").string();
  const std::string labels = (scratch.path() / "labels.jsonl").string();
  const auto& plan = plans[0];
  const std::size_t steps = plan.actions.size() + 1;
  const char* tasks[] = {"COLLECT", "STORE", "OBSERVE"};
  auto label_of = [&](std::size_t i) {
    formats::StepLabel l;
    l.current = i == 0 ? std::vector<std::string>{"START"} : std::vector<std::string>{tasks[i % 3]};
    if (i % 4 != 0) l.next = {tasks[(i + 1) % 3]};
    return l;
  };
  std::string token;
  int port = 0;
  {
    ServeProcess serve(scratch.path(), plan_file, labels);
    port = serve.port();
    httplib::Client client("127.0.0.1", port);
    token = join(client, "ann");
    for (std::size_t i = 0; i < steps / 2; ++i) {
      const auto l = label_of(i);
      ASSERT_EQ(put_label(client, token, plan.plan_id, i, l.current, l.next)->status, 200) << "step " << i;
    }
    serve.kill9();  // no chance to flush anything: only what was fsynced survives
  }
  ServeProcess serve(scratch.path(), plan_file, labels, port);
  httplib::Client client("127.0.0.1", serve.port());
  const auto session = Json::parse(client.Get("/api/session", bearer(token))->body);
  EXPECT_EQ(session.at("position").at("plan"), 0);
  EXPECT_EQ(session.at("position").at("step"), steps / 2) << "resumes at the first unlabeled step";
  for (std::size_t i = steps / 2; i < steps; ++i) {
    const auto l = label_of(i);
    ASSERT_EQ(put_label(client, token, plan.plan_id, i, l.current, l.next)->status, 200) << "step " << i;
  }
  const auto finished = client.Post("/api/finish", bearer(token), Json{{"plan_id", plan.plan_id}}.dump(), "application/json");
  ASSERT_EQ(finished->status, 200);
  EXPECT_EQ(Json::parse(finished->body).at("next_plan"), 1);
  EXPECT_EQ(put_label(client, token, plan.plan_id, 0, {"START"}, Json::array())->status, 409) << "finished is final";
  serve.kill9();

  // The label file is what `explica labels import` reads, and holds exactly the labels given.
  const auto imported = (scratch.path() / "labeled.rec").string();
  const auto result = test::run_explica("labels import " + plan_file + " " + labels + " --skip-unlabeled -o " + imported);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  std::ifstream in(labels);
  const auto read = formats::read_label_json_lines(in, labels);
  ASSERT_EQ(read.size(), 1u);
  formats::PlanLabels want{plan.plan_id, {}};
  for (std::size_t i = 0; i < steps; ++i) want.labels.push_back(label_of(i));
  EXPECT_EQ(read[0], want);
}

TEST_F(ServeTest, ATornJournalLineFromACrashIsCutAndTheRestReplayed) {
  const auto plans = rover_plans(scratch.path());
  std::string token;
  {
    LabelingService service(plans, options());
    token = service.join("ann").at("token");
    service.label("ann", plans[0].plan_id, 0, {"START"}, {"STORE"});
  }
  {
    std::ofstream journal(journal_path_for(options().labels), std::ios::app | std::ios::binary);
    journal << R"({"event":"label","annotator":"ann","plan_id":")";  // the write a crash cut short
  }
  LabelingService service(plans, options());
  EXPECT_EQ(service.authenticate(token), "ann");
  EXPECT_EQ(service.session("ann").at("position").at("step"), 1);
  service.label("ann", plans[0].plan_id, 1, {"COLLECT"}, {});
  LabelingService replayed(plans, options());
  EXPECT_EQ(replayed.session("ann").at("position").at("step"), 2);
}

TEST_F(ServeTest, AgreementCountsTheStepsAnnotatorsShare) {
  const auto plans = rover_plans(scratch.path());
  LabelingService service(plans, options());
  service.join("ann");
  service.join("ben");
  const std::string& id = plans[0].plan_id;
  service.label("ann", id, 0, {"START"}, {"COLLECT"});
  service.label("ben", id, 0, {"START"}, {"COLLECT"});
  service.label("ann", id, 1, {"COLLECT"}, {});
  service.label("ben", id, 1, {"OBSERVE"}, {});
  service.label("ann", id, 2, {"COLLECT"}, {});  // ben has not labeled step 2: not compared
  const auto a = service.session("ann").at("agreement");
  EXPECT_EQ(a.at("compared"), 2);
  EXPECT_EQ(a.at("agreed"), 1);
  EXPECT_DOUBLE_EQ(a.at("rate").get<double>(), 0.5);
  const auto summary = service.summary("ben");
  EXPECT_EQ(summary.at("rows").at(0).at("other_annotators"), 1);
  EXPECT_EQ(summary.at("rows").at(0).at("labeled"), 2);
  EXPECT_TRUE(service.summary("ben").at("rows").at(1).at("agreement").at("rate").is_null());
}

// A gripper plan (IPC prob01): a domain explica has no rules for.
formats::Plan gripper_plan() {
  const std::string dir = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/";
  formats::Plan plan;
  plan.plan_id = "gripper-prob01";
  plan.status = "solved";
  plan.problem.problem_id = "prob01";
  plan.problem.domain_name = "gripper-strips";
  plan.problem.domain_pddl = read_text(dir + "domain.pddl");
  plan.problem.problem_pddl = read_text(dir + "prob01.pddl");
  return plan;
}

TEST_F(ServeTest, AnyOtherPddlDomainGetsTheGenericView) {
  formats::Plan plan = gripper_plan();
  plan.actions = {"(pick ball1 rooma left)", "(move rooma roomb)", "(drop ball1 roomb left)"};
  // No public goal and no declared tasks: no task to choose from, the researcher must name them.
  EXPECT_THROW(LabelingService({plan}, options()), std::invalid_argument);
  auto o = options();
  o.tasks = {"CARRY", "RETURN"};
  LabelingService service({plan}, o);
  service.join("ann");
  const Json p = Json::parse(service.plan("ann", 0));
  const Json& view = p.at("view");
  EXPECT_EQ(view.at("view"), "generic");
  EXPECT_EQ(view.at("tasks"), Json({"CARRY", "RETURN"}));
  ASSERT_EQ(view.at("states").size(), 4u);
  EXPECT_EQ(view.at("states").at(1).at("added"), Json({"(carry ball1 left)"}));
  EXPECT_EQ(view.at("states").at(1).at("deleted"), Json({"(at ball1 rooma)", "(free left)"}));
  EXPECT_THROW(service.label("ann", plan.plan_id, 1, {"COLLECT"}, {}), ServiceError);
  EXPECT_NO_THROW(service.label("ann", plan.plan_id, 1, {"CARRY"}, {"CARRY"}));
}

TEST_F(ServeTest, ADomainsTasksComeFromItsRecordsAndMayBeSets) {
  const std::string dir = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/";
  formats::Plan plan = gripper_plan();
  plan.problem.public_goal = {"(at ball1 roomb)", "(at ball2 roomb)"};
  plan.actions = {"(pick ball1 rooma left)", "(pick ball2 rooma right)", "(move rooma roomb)"};
  {
    // Nothing declared: one task per goal predicate.
    LabelingService service({plan}, options());
    service.join("ann");
    const Json view = Json::parse(service.plan("ann", 0)).at("view");
    EXPECT_EQ(view.at("tasks"), Json({"AT"}));
    EXPECT_EQ(view.at("label_sets"), false);
  }
  // The domain's tasks file on the record, labels as sets: the page offers sets, the server takes them.
  plan.problem.attributes.push_back({"tasks", read_text(dir + "domain.tasks") + "labels: sets\n"});
  fs::remove(scratch.path() / "labels.jsonl");
  fs::remove(scratch.path() / "labels.jsonl.journal");
  LabelingService service({plan}, options());
  service.join("ann");
  const Json view = Json::parse(service.plan("ann", 0)).at("view");
  EXPECT_EQ(view.at("tasks"), Json({"DELIVER-BALL1", "DELIVER-BALL2"}));
  EXPECT_EQ(view.at("label_sets"), true);
  EXPECT_NO_THROW(service.label("ann", plan.plan_id, 3, {"DELIVER-BALL1", "DELIVER-BALL2"}, {"DELIVER-BALL1"}));
  EXPECT_THROW(service.label("ann", plan.plan_id, 3, {"DELIVER-BALL3"}, {}), ServiceError);
}

TEST_F(ServeTest, TheCommandBindsToLoopbackAndSaysWhereItListens) {
  rover_plans(scratch.path());
  ServeProcess serve(scratch.path(), (scratch.path() / "plans.rec").string(),
                     (scratch.path() / "labels.jsonl").string());
  EXPECT_GT(serve.port(), 0);  // the address printed is 127.0.0.1: loopback unless --listen
  const auto bad = test::run_explica("serve --plans " + (scratch.path() / "plans.rec").string() +
                                     " --labels /no/such/folder/labels.jsonl");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--labels"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace explica::pipelines::serve

namespace explica::pipelines::serve {
namespace {

// The loop's last part: pipelines/human.toml imports the label file and trains and scores; out
// of the box it runs on the committed example, which says in every line that it is simulated.
TEST_F(ServeTest, TheHumanPipelineRunsOnTheCommittedSimulatedExample) {
  const fs::path example = fs::path(EXPLICA_SOURCE_DIR) / "datasets/rover/human-labels-SIMULATED.jsonl";
  std::ifstream in(example);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line); ++lines)
    EXPECT_EQ(line.rfind(R"({"simulated":"SIMULATED, not from people)", 0), 0u) << "line " << lines + 1;
  EXPECT_EQ(lines, 36u);
  const auto run = test::run_explica("run " + std::string(EXPLICA_SOURCE_DIR) + "/pipelines/human.toml --out " +
                                     (scratch.path() / "out").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(fs::exists(scratch.path() / "out/scores.rec"));
  EXPECT_NE(read_text(scratch.path() / "out/report.md").find("test plans (12)"), std::string::npos);
}

}  // namespace
}  // namespace explica::pipelines::serve

namespace explica::pipelines::serve {
namespace {

// A label file the researcher already had (written without a final newline) is appended to, not
// cut: only a torn, incomplete line is taken for a crash's leftover.
TEST_F(ServeTest, AnExistingLabelFileWithoutAFinalNewlineKeepsItsLastLine) {
  const auto plans = rover_plans(scratch.path());
  const std::string kept = R"({"plan_id":"from-elsewhere","labels":[{"current":["START"],"next":[]}]})";
  { std::ofstream(options().labels, std::ios::binary) << kept; }
  LabelingService service(plans, options());
  service.join("ann");
  const auto& plan = plans[0];
  for (std::size_t i = 0; i <= plan.actions.size(); ++i)
    service.label("ann", plan.plan_id, i, i == 0 ? std::vector<std::string>{"START"} : std::vector<std::string>{}, {});
  service.finish("ann", plan.plan_id);
  std::ifstream in(options().labels);
  const auto read = formats::read_label_json_lines(in, options().labels.string());
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].plan_id, "from-elsewhere");
  EXPECT_EQ(read[1].plan_id, plan.plan_id);
}

}  // namespace
}  // namespace explica::pipelines::serve
