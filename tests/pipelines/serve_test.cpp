// explica serve (pipelines/serve/): the labeling server as an annotator and a researcher meet
// it.  HTTP on 127.0.0.1 with an ephemeral port; tokens keep annotators apart; a label that is
// not one of the domain's tasks is refused with a message; the journal survives SIGKILL and the
// label file is what `explica labels import` reads; the generic view works for a PDDL domain
// explica knows nothing about.
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "formats/label_files.hpp"
#include "formats/record_file_stream.hpp"
#include "pipelines/serve/api_requests.hpp"
#include "pipelines/serve/http_server.hpp"
#include "pipelines/serve/labeling_service.hpp"
#include "planner/planner.hpp"
#include "planner/task.hpp"
#include "planner/validator.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

extern char** environ;

namespace explica::pipelines::serve {
namespace {
using explica::test::slurp;

namespace fs = std::filesystem;
using formats::Json;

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
  explicit RunningServer(LabelingService& service, ServerLimits limits = {}) : server_(service, limits) {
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
  const std::string journal = slurp(journal_path_for(options().labels));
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
  EXPECT_EQ(slurp(journal_path_for(options().labels)).find("\"label\""), std::string::npos);
}

// `explica serve` as a process: label, SIGKILL, restart, resume, finish, import.
class ServeProcess {
 public:
  ServeProcess(const fs::path& folder, const std::string& plans, const std::string& labels, int port = 0,
               const std::string& options = "")
      : err_(folder / ("serve-" + std::to_string(++starts_) + ".err")) {
    const std::string command = std::string(EXPLICA_BINARY) + " serve --plans " + plans + " --labels " + labels +
                                " --port " + std::to_string(port) + " " + options + " 2>" + err_.string();
    const char* argv[] = {"/bin/sh", "-c", nullptr, nullptr};
    const std::string exec = "exec " + command;
    argv[2] = exec.c_str();
    EXPECT_EQ(::posix_spawn(&pid_, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
    const std::regex address(R"(http://127\.0\.0\.1:(\d+)/)");
    for (int k = 0; k < 200 && port_ == 0; ++k) {
      std::smatch m;
      const std::string text = slurp(err_);
      if (std::regex_search(text, m, address)) port_ = std::stoi(m[1].str());
      else std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_GT(port_, 0) << slurp(err_);
  }
  ~ServeProcess() { kill9(); }
  void kill9() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  int port() const { return port_; }
  void send_signal(int s) const { ::kill(pid_, s); }
  // Exit code or -signal; -1000 when it had not ended within `limit` (it is then killed).
  int wait(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill9();
    return -1000;
  }
  std::string errors() const { return slurp(err_); }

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
  ASSERT_EQ(service.warnings().size(), 1u) << "the cut is reported, naming the journal";
  EXPECT_EQ(service.warnings()[0].rfind(journal_path_for(options().labels).string() + ": line 3 is torn", 0), 0u)
      << service.warnings()[0];
  EXPECT_EQ(service.authenticate(token), "ann");
  EXPECT_EQ(service.session("ann").at("position").at("step"), 1);
  service.label("ann", plans[0].plan_id, 1, {"COLLECT"}, {});
  LabelingService replayed(plans, options());
  EXPECT_TRUE(replayed.warnings().empty());
  EXPECT_EQ(replayed.session("ann").at("position").at("step"), 2);
}

// The same through `explica serve`: after a crash the server starts, says what it cut, and every
// complete entry is kept.
TEST_F(ServeTest, TheServerStartsAfterATornJournalWarnsAndKeepsEveryCompleteEntry) {
  const auto plans = rover_plans(scratch.path());
  std::string token;
  {
    LabelingService service(plans, options());
    token = service.join("ann").at("token");
    service.label("ann", plans[0].plan_id, 0, {"START"}, {"STORE"});
    service.label("ann", plans[0].plan_id, 1, {"STORE"}, {});
  }
  { std::ofstream(journal_path_for(options().labels), std::ios::app | std::ios::binary) << R"({"event":"lab)"; }
  ServeProcess serve(scratch.path(), (scratch.path() / "plans.rec").string(), options().labels.string());
  ASSERT_GT(serve.port(), 0);
  EXPECT_NE(serve.errors().find("warning: " + journal_path_for(options().labels).string() + ": line 4 is torn"),
            std::string::npos)
      << serve.errors();
  httplib::Client client("127.0.0.1", serve.port());
  const auto session = client.Get("/api/session", bearer(token));
  ASSERT_TRUE(session && session->status == 200);
  EXPECT_EQ(Json::parse(session->body).at("position").at("step"), 2) << "both acknowledged labels are kept";
}

// Request bodies (issue 24, item 4): exact JSON types and UTF-8, each refusal a 400 that names
// the field; through the service's request handler (no socket) and once over HTTP.
TEST_F(ServeTest, RequestBodiesTakeOnlyExactTypesAndUtf8AndNameTheField) {
  const auto plans = rover_plans(scratch.path());
  LabelingService service(plans, options());
  const std::string token = service.join("ann").at("token");
  const std::string id = plans[0].plan_id;
  auto put = [&](const std::string& body) {
    return handle_api_request(service, {"PUT", "/api/labels", "Bearer " + token, body});
  };
  auto expect_400 = [&](const ApiReply& r, const std::string& words) {
    EXPECT_EQ(r.status, 400) << r.body;
    const Json reply = Json::parse(r.body);  // always JSON that can be sent
    EXPECT_NE(reply.at("error").get<std::string>().find(words), std::string::npos) << r.body;
  };
  const std::string head = R"({"plan_id":")" + id + R"(","current":["START"],"next":["STORE"],"step":)";
  expect_400(put(head + "1.5}"), "field 'step' must be a whole number");
  expect_400(put(head + "1.5}"), "found the real 1.5");
  expect_400(put(head + "0.0}"), "field 'step'");  // a real is never an integer, whatever its value
  expect_400(put(head + "-1}"), "field 'step'");
  expect_400(put(head + "\"0\"}"), "found a string");
  expect_400(put(R"({"plan_id":7,"step":0,"current":["START"],"next":[]})"), "field 'plan_id' must be a string");
  expect_400(put(R"({"plan_id":")" + id + R"(","step":0,"current":["START"],"next":[3]})"),
             "field 'next[0]' must be a string");
  expect_400(put(R"({"plan_id":")" + id + "\",\"step\":0,\"current\":[\"START\"],\"next\":[\"ST\xff\"]}"),
             "field 'next[0]': not valid UTF-8");
  expect_400(handle_api_request(service, {"POST", "/api/join", "", "{\"annotator\":\"b\xc3\x28\"}"}),
             "field 'annotator': not valid UTF-8");
  expect_400(handle_api_request(service, {"POST", "/api/join", "", "{\"annotator\":1.0}"}),
             "field 'annotator' must be a string");
  EXPECT_EQ(put(head + "0}").status, 200) << "an exact integer is taken";
  EXPECT_EQ(slurp(journal_path_for(options().labels)).find("\"step\":1"), std::string::npos)
      << "1.5 never became step 1";

  RunningServer server(service);
  httplib::Client client("127.0.0.1", server.port());
  const auto res = client.Post("/api/join", "{\"annotator\":\"b\xff\"}", "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400) << res->body;
  EXPECT_NE(Json::parse(res->body).at("error").get<std::string>().find("not valid UTF-8"), std::string::npos)
      << res->body;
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
  plan.problem.domain_pddl = slurp(dir + "domain.pddl");
  plan.problem.problem_pddl = slurp(dir + "prob01.pddl");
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

// The explanation of a plan (stages/explanation.hpp) is for the annotator who finished it: before
// that it would sway the labels.  Through the HTTP route, one entry per action, the causal links
// a person can check: the drop needs the pick's (carry ball1 left) and achieves the goal atom.
TEST_F(ServeTest, AFinishedPlanIsExplainedToItsAnnotatorOnly) {
  const std::string dir = std::string(EXPLICA_SOURCE_DIR) + "/datasets/ipc/gripper/";
  formats::Plan plan;
  plan.plan_id = "gripper-prob01";
  plan.status = "solved";
  plan.problem.problem_id = "prob01";
  plan.problem.domain_pddl = slurp(dir + "domain.pddl");
  plan.problem.problem_pddl = slurp(dir + "prob01.pddl");
  plan.problem.public_goal = {"(at ball1 roomb)"};
  plan.actions = {"(pick ball1 rooma left)", "(move rooma roomb)", "(drop ball1 roomb left)", "(move roomb rooma)"};
  auto o = options();
  o.tasks = {"CARRY"};
  LabelingService service({plan}, o);
  RunningServer server(service);
  httplib::Client client("127.0.0.1", server.port());
  const std::string ann = join(client, "ann"), ben = join(client, "ben");
  EXPECT_EQ(client.Get("/api/plans/0/explanation", bearer(ann))->status, 409);
  EXPECT_EQ(client.Get("/api/plans/0/explanation")->status, 401);
  ASSERT_EQ(put_label(client, ann, plan.plan_id, 0, {"START"}, {"CARRY"})->status, 200);
  for (std::size_t step = 1; step <= 4; ++step)
    ASSERT_EQ(put_label(client, ann, plan.plan_id, step, step == 4 ? Json::array() : Json({"CARRY"}), Json::array())->status, 200);
  EXPECT_EQ(client.Get("/api/plans/0/explanation", bearer(ann))->status, 409);  // labeled, not finished
  ASSERT_EQ(client.Post("/api/finish", bearer(ann), Json{{"plan_id", plan.plan_id}}.dump(), "application/json")->status, 200);
  const auto res = client.Get("/api/plans/0/explanation", bearer(ann));
  ASSERT_EQ(res->status, 200) << res->body;
  const Json j = Json::parse(res->body);
  EXPECT_EQ(j.at("plan_id"), plan.plan_id);
  const Json& e = j.at("explanation");
  EXPECT_TRUE(e.at("model").is_null());
  ASSERT_EQ(e.at("actions").size(), 4u);
  const Json& drop = e.at("actions").at(2);
  EXPECT_EQ(drop.at("achieves_goal"), Json({"(at ball1 roomb)"}));
  std::map<std::string, int> from;
  for (const Json& n : drop.at("needs")) from[n.at("fact").get<std::string>()] = n.at("from").get<int>();
  EXPECT_EQ(from, (std::map<std::string, int>{{"(at-robby roomb)", 2}, {"(carry ball1 left)", 1}}));
  EXPECT_EQ(e.at("most_likely_inexplicable"), Json({4}));
  EXPECT_EQ(client.Get("/api/plans/0/explanation", bearer(ben))->status, 409);  // ben has not finished it
  EXPECT_EQ(client.Get("/api/plans/7/explanation", bearer(ann))->status, 404);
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
  plan.problem.attributes.push_back({"tasks", slurp(dir + "domain.tasks") + "labels: sets\n"});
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
  EXPECT_NE(slurp(scratch.path() / "out/report.md").find("test plans (12)"), std::string::npos);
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

// SIGTERM / SIGINT end the server within a bounded time even while a client holds a request
// open, sending one byte now and then (issue 24, item 2): the server's orderly stop waits for
// its connection threads, and a trickling client keeps one reading for as long as it trickles;
// the shutdown deadline (pipelines/dds/termination_signals.hpp, 5 s) ends the process.
class ServeSignals : public ServeTest, public ::testing::WithParamInterface<int> {};

TEST_P(ServeSignals, EndsWithinTheDeadlineWhileAClientTricklesARequest) {
  rover_plans(scratch.path());
  ServeProcess serve(scratch.path(), (scratch.path() / "plans.rec").string(),
                     (scratch.path() / "labels.jsonl").string());
  ASSERT_GT(serve.port(), 0);
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(serve.port()));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  std::atomic<bool> stop{false};
  std::thread trickle([&] {
    const std::string start = "GET / HTTP/1.1\r\nHost: x\r\n";
    [[maybe_unused]] ssize_t n = ::send(fd, start.data(), start.size(), MSG_NOSIGNAL);
    while (!stop) {  // a header that never ends, one byte every 200 ms (well inside any read timeout)
      n = ::send(fd, "X", 1, MSG_NOSIGNAL);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  serve.send_signal(GetParam());
  const auto start = std::chrono::steady_clock::now();
  const int code = serve.wait(std::chrono::seconds(15));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stop = true;
  trickle.join();
  ::close(fd);
  EXPECT_NE(code, -1000) << "explica serve still ran 15 s after the signal:\n" << serve.errors();
  EXPECT_LT(seconds, 12) << serve.errors();
  EXPECT_TRUE(code == 0 || code == 128 + GetParam()) << code << "\n" << serve.errors();
}

INSTANTIATE_TEST_SUITE_P(Signals, ServeSignals, ::testing::Values(SIGTERM, SIGINT),
                         [](const auto& param_info) { return std::string(param_info.param == SIGTERM ? "Sigterm" : "Sigint"); });

// Issue 33: what `explica serve` checks before it starts, and that a slow client cannot starve
// the others.

// A client socket from `source` (127.0.0.x) to 127.0.0.1:port; -1 when it cannot connect.
int connect_from(const char* source, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in local{};
  local.sin_family = AF_INET;
  ::inet_pton(AF_INET, source, &local.sin_addr);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&local), sizeof local) != 0 ||
      ::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    if (fd >= 0) ::close(fd);
    return -1;
  }
  return fd;
}

// Half-open requests: each connection sends a request line and headers that never end, one byte
// every 200 ms (inside any read timeout), until stop().
class Slowloris {
 public:
  Slowloris(int port, int connections, const char* source = "127.0.0.1") {
    for (int k = 0; k < connections; ++k) {
      const int fd = connect_from(source, port);
      EXPECT_GE(fd, 0) << "connection " << k;
      if (fd < 0) continue;
      const std::string start = "GET /api/health HTTP/1.1\r\nHost: x\r\n";
      [[maybe_unused]] ssize_t n = ::send(fd, start.data(), start.size(), MSG_NOSIGNAL);
      fds_.push_back(fd);
    }
    thread_ = std::thread([this] {
      while (!stop_) {
        for (const int fd : fds_) [[maybe_unused]] ssize_t n = ::send(fd, "X", 1, MSG_NOSIGNAL);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    });
  }
  ~Slowloris() {
    stop_ = true;
    thread_.join();
    for (const int fd : fds_) ::close(fd);
  }
  const std::vector<int>& sockets() const { return fds_; }

 private:
  std::vector<int> fds_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// GET /api/health from `source` on a fresh connection; the status and the seconds it took (-1: none).
std::pair<int, double> health(int port, const char* source = "127.0.0.1") {
  const auto start = std::chrono::steady_clock::now();
  const int fd = connect_from(source, port);
  if (fd < 0) return {-1, 0};
  timeval limit{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
  const std::string request = "GET /api/health HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n";
  [[maybe_unused]] ssize_t sent = ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  char buffer[512] = {};
  const ssize_t n = ::recv(fd, buffer, sizeof buffer - 1, 0);
  ::close(fd);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  int status = -1;
  if (n > 12 && std::string(buffer, 9) == "HTTP/1.1 ") status = std::atoi(buffer + 9);
  return {status, seconds};
}

TEST_F(ServeTest, SixteenSlowlorisConnectionsDoNotStarveASecondClient) {
  rover_plans(scratch.path());
  ServeProcess serve(scratch.path(), (scratch.path() / "plans.rec").string(), options().labels.string());
  ASSERT_GT(serve.port(), 0);
  Slowloris slow(serve.port(), 20);  // more than cpp-httplib's 8 pooled threads, and than 16
  ASSERT_EQ(slow.sockets().size(), 20u);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // every one of them is inside its request
  for (int k = 0; k < 3; ++k) {
    const auto [status, seconds] = health(serve.port());
    EXPECT_EQ(status, 200) << serve.errors();
    EXPECT_LT(seconds, 1.0) << "GET /api/health took " << seconds << " s beside 20 half-open requests";
  }
}

TEST_F(ServeTest, OneAddressGetsAtMostItsShareOfConnections) {
  rover_plans(scratch.path());
  ServeProcess serve(scratch.path(), (scratch.path() / "plans.rec").string(), options().labels.string(), 0,
                     "--max-connections-per-address 8");
  ASSERT_GT(serve.port(), 0);
  Slowloris slow(serve.port(), 8, "127.0.0.2");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto [refused, refused_seconds] = health(serve.port(), "127.0.0.2");  // the ninth from that address
  EXPECT_EQ(refused, 503);
  EXPECT_LT(refused_seconds, 1.0);
  const auto [status, seconds] = health(serve.port(), "127.0.0.1");  // another address: served at once
  EXPECT_EQ(status, 200);
  EXPECT_LT(seconds, 1.0);
}

TEST_F(ServeTest, ARequestThatTricklesPastItsDeadlineIsClosed) {
  LabelingService service(rover_plans(scratch.path()), options());
  ServerLimits limits;
  limits.request_deadline = std::chrono::milliseconds(1000);
  RunningServer server(service, limits);
  Slowloris slow(server.port(), 1);
  const int fd = slow.sockets().at(0);
  timeval limit{4, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
  const auto start = std::chrono::steady_clock::now();
  // Whatever the server answers a half request (cpp-httplib: 400), the connection then ends.
  std::string answer;
  char buffer[256];
  ssize_t n;
  while ((n = ::recv(fd, buffer, sizeof buffer, 0)) > 0) answer.append(buffer, static_cast<std::size_t>(n));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(n, 0) << "still open after " << seconds << " s; answered: " << answer;
  EXPECT_GT(seconds, 0.5);
  EXPECT_LT(seconds, 3.0);
}

TEST_F(ServeTest, TasksAreCheckedAndNothingIsCreatedBeforeTheSocketIsBound) {
  rover_plans(scratch.path());
  const std::string plans = (scratch.path() / "plans.rec").string();
  const fs::path labels = scratch.path() / "labels.jsonl";
  auto serve = [&](const std::string& options) {
    return test::run_shell("timeout 20 " + std::string(EXPLICA_BINARY) + " serve --plans " + plans + " --labels " +
                           labels.string() + " " + options + " 2>&1");
  };
  const auto missing = serve("--port 0 --tasks /missing/path");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("/missing/path: cannot read: No such file or directory"), std::string::npos)
      << missing.output;
  const auto start = serve("--port 0 --tasks START");
  EXPECT_EQ(start.exit_code, 2);
  EXPECT_NE(start.output.find("--tasks: task name 'START' is empty, '-', 'START' or contains"), std::string::npos)
      << start.output;
  const auto spaced = serve("--port 0 --tasks 'A B,C'");
  EXPECT_EQ(spaced.exit_code, 2);
  EXPECT_NE(spaced.output.find("task name 'A B'"), std::string::npos) << spaced.output;
  // A port in use and an address not of this machine: exit 2, and no label file or journal.
  const int taken = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(taken, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(taken, 1), 0);
  socklen_t length = sizeof address;
  ::getsockname(taken, reinterpret_cast<sockaddr*>(&address), &length);
  const auto in_use = serve("--port " + std::to_string(ntohs(address.sin_port)));
  ::close(taken);
  EXPECT_EQ(in_use.exit_code, 2);
  EXPECT_NE(in_use.output.find("--listen/--port: cannot listen on 127.0.0.1:"), std::string::npos) << in_use.output;
  const auto elsewhere = serve("--port 0 --listen 192.0.2.1");  // TEST-NET-1: no address of this machine
  EXPECT_EQ(elsewhere.exit_code, 2) << elsewhere.output;
  EXPECT_FALSE(fs::exists(labels));
  EXPECT_FALSE(fs::exists(journal_path_for(labels)));
  // The names a tasks file allows, given on the command line, are taken.
  ServeProcess ok(scratch.path(), plans, labels.string(), 0, "--tasks COLLECT,STORE,OBSERVE");
  EXPECT_GT(ok.port(), 0) << ok.errors();
}

}  // namespace
}  // namespace explica::pipelines::serve
