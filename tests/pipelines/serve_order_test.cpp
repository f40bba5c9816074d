// explica serve --order uncertainty | random (pipelines/serve/plan_order.hpp, issue 37): with a
// fixed model the plans come in the order of their token entropy, computed here independently
// from the model's marginals; annotators working at once never get the same plan unless
// --overlap asks for it; the journal says why each plan was chosen and by which model version;
// the background retraining installs new versions and a restart resumes where it was.
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <regex>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include "formats/record_file_stream.hpp"
#include "pipelines/serve/labeling_service.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/featurize.hpp"
#include "stages/score.hpp"
#include "tests/pipelines/command_runner.hpp"
#include "tests/scratch_directory.hpp"
#include "tests/text_files.hpp"

extern char** environ;

namespace explica::pipelines::serve {
namespace {

namespace fs = std::filesystem;
using formats::Json;

// Rover plans of `count` generated problems (seed), solved by FF.
std::vector<formats::Plan> rover_plans(const fs::path& folder, const std::string& name, int count, int seed) {
  const auto problems = (folder / (name + "-problems.rec")).string(), plans = (folder / (name + "-plans.rec")).string();
  EXPECT_EQ(test::run_explica("generate --count " + std::to_string(count) + " --seed " + std::to_string(seed) +
                              " --first-index " + std::to_string(1000 * seed) + " -o " + problems)
                .exit_code,
            0);
  EXPECT_EQ(test::run_explica("stage solve --in problems=" + problems + " -o " + plans + " -p search=ff -p threads=1")
                .exit_code,
            0);
  std::vector<formats::Plan> out;
  formats::RecordFileSource<formats::Plan> source(plans);
  formats::Plan p;
  while (source.next(p))
    if (p.status == "solved") out.push_back(p);
  return out;
}

class ServeOrderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    plans_ = rover_plans(scratch.path(), "serve", 10, 7);
    // A model of a few plans labeled by the rover ground truth: unsure of much, sure of some.
    rover_plans(scratch.path(), "train", 3, 8);
    const fs::path d = scratch.path();
    const std::string train_plans = (d / "train-plans.rec").string(), labeled = (d / "labeled.rec").string(),
                      features = (d / "features.rec").string(), model = (d / "model.rec").string();
    ASSERT_EQ(test::run_explica("stage label --in plans=" + train_plans + " -o " + labeled +
                                " -p labeler=rover-oracle -p threads=1")
                  .exit_code,
              0);
    ASSERT_EQ(test::run_explica("stage featurize --in plans=" + labeled + " -o " + features +
                                " -p templates=paper -p threads=1")
                  .exit_code,
              0);
    const auto trained = test::run_explica("stage train --in sequences=" + features + " -o " + model);
    ASSERT_EQ(trained.exit_code, 0) << trained.output;
    model_ = std::make_shared<ModelInput>(load_model_file(model));
  }

  ServiceOptions options(OrderKind kind, unsigned overlap = 1, unsigned retrain_every = 0) const {
    ServiceOptions o;
    o.labels = scratch.path() / "labels.jsonl";
    o.model = std::make_shared<const crf::Model>(model_->model);
    o.templates = model_->templates;
    o.scheme = model_->scheme;
    o.order.kind = kind;
    o.order.density_beta = 0;  // the entropy order itself
    o.order.overlap = overlap;
    o.order.retrain_every = retrain_every;
    o.order.retrain_seconds = 0;
    return o;
  }

  // Labels the annotator's plan `index` (every action ∅, a_0's next COLLECT) and finishes it;
  // returns the next plan the server gives.
  static std::size_t label_and_finish(LabelingService& service, const std::vector<formats::Plan>& plans,
                                      const std::string& annotator, std::size_t index) {
    const formats::Plan& p = plans[index];
    service.label(annotator, p.plan_id, 0, {"START"}, {"COLLECT"});
    for (std::size_t i = 1; i <= p.actions.size(); ++i) service.label(annotator, p.plan_id, i, {}, {});
    return service.finish(annotator, p.plan_id).at("next_plan").get<std::size_t>();
  }

  std::vector<Json> journal_events(const std::string& event) const {
    std::vector<Json> out;
    std::istringstream in(test::slurp(journal_path_for(scratch.path() / "labels.jsonl")));
    for (std::string line; std::getline(in, line);) {
      const Json j = Json::parse(line);
      if (j.at("event") == event) out.push_back(j);
    }
    return out;
  }

  test::ScratchDirectory scratch{"explica-serve-order"};
  std::vector<formats::Plan> plans_;
  std::shared_ptr<ModelInput> model_;
};

TEST_F(ServeOrderTest, WithAFixedModelThePlansComeInTheOrderOfTheirTokenEntropy) {
  ASSERT_GE(plans_.size(), 8u);
  // The token entropy of each plan, from the model's marginals, computed here.
  std::vector<double> entropy;
  stages::FeaturizeParameters fp{model_->templates, model_->scheme, 1};
  stages::FeaturizeCache cache;
  for (const auto& plan : plans_) {
    const auto items = stages::featurize_plan(formats::LabeledPlan{plan, {}, ""}, cache, fp).items;
    const crf::EncodedSequence seq = stages::encode_items(model_->model, items);
    const std::vector<double> p = model_->model.marginals(seq);
    double h = 0;
    for (double q : p)
      if (q > 0) h -= q * std::log(q);
    entropy.push_back(h / static_cast<double>(seq.length()));
  }
  std::vector<std::size_t> expected(plans_.size());
  std::iota(expected.begin(), expected.end(), std::size_t{0});
  std::stable_sort(expected.begin(), expected.end(), [&](std::size_t a, std::size_t b) { return entropy[a] > entropy[b]; });

  LabelingService service(plans_, options(OrderKind::uncertainty));
  service.join("ann");
  std::vector<std::size_t> order;
  std::size_t next = service.session("ann").at("position").at("plan").get<std::size_t>();
  while (next < plans_.size()) {
    order.push_back(next);
    next = label_and_finish(service, plans_, "ann", next);
  }
  EXPECT_EQ(order, expected);
  // Why each plan was chosen: its entropy, by model version 0 (the --model file).
  const auto assigned = journal_events("assign");
  ASSERT_EQ(assigned.size(), plans_.size());
  for (std::size_t k = 0; k < assigned.size(); ++k) {
    EXPECT_EQ(assigned[k].at("plan_id"), plans_[expected[k]].plan_id);
    EXPECT_EQ(assigned[k].at("order"), "uncertainty");
    EXPECT_EQ(assigned[k].at("strategy"), "entropy");
    EXPECT_NEAR(assigned[k].at("score").get<double>(), entropy[expected[k]], 1e-9);
    EXPECT_EQ(assigned[k].at("model_version"), 0);
  }
  EXPECT_TRUE(journal_events("model").empty());  // retraining off
  // The page numbers the plan among the annotator's own, and a plan not given is refused.
  const Json first = Json::parse(service.plan("ann", expected[0]));
  EXPECT_EQ(first.at("order"), (Json{{"kind", "uncertainty"}, {"position", 1}}));
}

// Four annotators ask for plans at the same time, from four threads: with --overlap 1 every plan
// goes to exactly one of them; with --overlap 2 to exactly two, never twice to the same one.
void expect_each_plan_given(LabelingService& service, const std::vector<formats::Plan>& plans, unsigned overlap) {
  std::mutex mutex;
  std::map<std::string, std::vector<std::size_t>> got;
  std::vector<std::thread> threads;
  for (const std::string who : {"a1", "a2", "a3", "a4"}) {
    service.join(who);
    threads.emplace_back([&, who] {
      std::size_t next = service.session(who).at("position").at("plan").get<std::size_t>();
      while (next < plans.size()) {
        {
          std::lock_guard lock(mutex);
          got[who].push_back(next);
        }
        const formats::Plan& p = plans[next];
        service.label(who, p.plan_id, 0, {"START"}, {});
        for (std::size_t i = 1; i <= p.actions.size(); ++i) service.label(who, p.plan_id, i, {}, {});
        next = service.finish(who, p.plan_id).at("next_plan").get<std::size_t>();
      }
    });
  }
  for (auto& t : threads) t.join();
  std::map<std::size_t, unsigned> times;
  for (const auto& [who, mine] : got) {
    EXPECT_EQ(std::set<std::size_t>(mine.begin(), mine.end()).size(), mine.size()) << who << " got a plan twice";
    for (const std::size_t k : mine) ++times[k];
  }
  ASSERT_EQ(times.size(), plans.size());
  for (const auto& [k, n] : times) EXPECT_EQ(n, overlap) << "plan " << k;
}

TEST_F(ServeOrderTest, AnnotatorsAtOnceNeverGetTheSamePlanUnlessOverlapAsksForIt) {
  {
    LabelingService service(plans_, options(OrderKind::uncertainty, 1));
    expect_each_plan_given(service, plans_, 1);
    // An annotator cannot open or label a plan the server gave someone else.
    const auto assigned = journal_events("assign");
    const std::string other = assigned[0].at("annotator") == "a1" ? "a2" : "a1";
    std::size_t index = 0;
    while (plans_[index].plan_id != assigned[0].at("plan_id")) ++index;
    EXPECT_THROW(service.plan(other, index), ServiceError);
  }
  fs::remove(scratch.path() / "labels.jsonl");
  fs::remove(journal_path_for(scratch.path() / "labels.jsonl"));
  {
    LabelingService service(plans_, options(OrderKind::random, 2));
    expect_each_plan_given(service, plans_, 2);
    const auto assigned = journal_events("assign");
    EXPECT_EQ(assigned.size(), 2 * plans_.size());
    EXPECT_EQ(assigned.front().at("strategy"), "random");
  }
}

TEST_F(ServeOrderTest, TheModelIsRetrainedInTheBackgroundAndARestartResumes) {
  std::size_t open = 0;
  {
    LabelingService service(plans_, options(OrderKind::uncertainty, 1, 2));
    service.join("ann");
    std::size_t next = service.session("ann").at("position").at("plan").get<std::size_t>();
    for (int k = 0; k < 2; ++k) next = label_and_finish(service, plans_, "ann", next);
    service.order()->wait_until_idle();
    const auto models = journal_events("model");
    ASSERT_EQ(models.size(), 1u);
    EXPECT_EQ(models[0].at("version"), 1);
    EXPECT_EQ(models[0].at("sequences"), 2);
    EXPECT_EQ(service.order()->model_version(), 1u);
    // The plan chosen after the retraining says so (the one given at the second finish may
    // still be version 0's: choosing never waits for a training).
    next = label_and_finish(service, plans_, "ann", next);
    EXPECT_EQ(journal_events("assign").back().at("model_version"), 1);
    open = next;
  }
  // A restart: the same open plan for ann, and the finished labels retrain a version 2 at once.
  LabelingService again(plans_, options(OrderKind::uncertainty, 1, 2));
  EXPECT_EQ(again.session("ann").at("position").at("plan").get<std::size_t>(), open);
  again.order()->wait_until_idle();
  const auto models = journal_events("model");
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(models[1].at("version"), 2);
  EXPECT_EQ(models[1].at("sequences"), 3);
}

TEST_F(ServeOrderTest, TheFileOrderWritesNoReasonsAndTheCommandRefusesWhatDoesNotFit) {
  LabelingService service(plans_, options(OrderKind::file));
  service.join("ann");
  EXPECT_EQ(service.session("ann").at("position").at("plan"), 0);
  EXPECT_FALSE(Json::parse(service.plan("ann", 3)).contains("order"));  // every plan open to everyone
  EXPECT_TRUE(journal_events("assign").empty());
  const std::string plans = (scratch.path() / "serve-plans.rec").string(),
                    labels = (scratch.path() / "other.jsonl").string();
  auto r = test::run_explica("serve --plans " + plans + " --labels " + labels + " --order uncertainty --port 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--order uncertainty needs --model"), std::string::npos) << r.output;
  r = test::run_explica("serve --plans " + plans + " --labels " + labels + " --overlap 2 --port 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--overlap applies to --order uncertainty or random"), std::string::npos) << r.output;
}

// docs/labeling.md, "Fewer labels": its commands as a user types them.  `explica run human`, then
// `explica serve ... --model out/human/model.rec --order uncertainty` as a process; an annotator
// joins and asks where to start; the journal's assign line says why that plan.
TEST(ServeOrderGuide, TheGuidesCommandsServeTheLeastCertainPlanFirst) {
  test::ScratchDirectory scratch("explica-serve-order-guide");
  const fs::path out = scratch.path() / "out";
  const auto run = test::run_explica("run " + std::string(EXPLICA_SOURCE_DIR) + "/pipelines/human.toml --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const fs::path err = scratch.path() / "serve.err", labels = scratch.path() / "labels.jsonl";
  const std::string command = "exec " + std::string(EXPLICA_BINARY) + " serve --plans " + (out / "all_plans.rec").string() +
                              " --labels " + labels.string() + " --model " + (out / "model.rec").string() +
                              " --order uncertainty --port 0 2>" + err.string();
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = -1;
  ASSERT_EQ(::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  int port = 0;
  const std::regex address(R"(http://127\.0\.0\.1:(\d+)/)");
  for (int k = 0; k < 300 && port == 0; ++k) {
    std::smatch m;
    const std::string text = test::slurp(err);
    if (std::regex_search(text, m, address)) port = std::stoi(m[1].str());
    else std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::string session;
  if (port > 0) {
    httplib::Client client("127.0.0.1", port);
    const auto joined = client.Post("/api/join", R"({"annotator":"ann"})", "application/json");
    if (joined && joined->status == 200) {
      const std::string token = Json::parse(joined->body).at("token");
      const auto res = client.Get("/api/session", {{"Authorization", "Bearer " + token}});
      if (res) session = res->body;
    }
  }
  ::kill(pid, SIGTERM);
  ::waitpid(pid, nullptr, 0);
  ASSERT_GT(port, 0) << test::slurp(err);
  EXPECT_NE(test::slurp(err).find("order uncertainty, each plan to at most 1 annotator(s)"), std::string::npos);
  ASSERT_FALSE(session.empty());
  EXPECT_EQ(Json::parse(session).at("order"), "uncertainty");
  const std::string journal = test::slurp(journal_path_for(labels));
  EXPECT_NE(journal.find(R"("event":"assign","annotator":"ann")"), std::string::npos) << journal;
  EXPECT_NE(journal.find(R"("order":"uncertainty","strategy":"entropy","score":)"), std::string::npos) << journal;
}

}  // namespace
}  // namespace explica::pipelines::serve
