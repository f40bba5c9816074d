// Fuzz target: a request body -> the labeling server's request handler (pipelines/serve/
// api_requests.hpp), as `explica serve` hands it every /api/ request, without the socket.  The
// body is sent to each route that reads one (join, labels, finish), with a valid token.
// Findings besides crashes: a reply that is not JSON (it could not be sent), a 500 (the client's
// error must be a 4xx: 500 is only for a journal that cannot be written), and a saved label
// whose "step" was not an exact JSON integer (issue 24: 1.5 is not step 1).
#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <memory>
#include <string>

#include "pipelines/serve/api_requests.hpp"
#include "pipelines/serve/labeling_service.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;
using explica::formats::Json;
using namespace explica::pipelines::serve;

constexpr const char* kDomain =
    "(define (domain tiny) (:requirements :strips) (:predicates (at ?x))\n"
    " (:action go :parameters (?from ?to) :precondition (at ?from) :effect (and (at ?to) (not (at ?from)))))\n";
constexpr const char* kProblem = "(define (problem p1) (:domain tiny) (:objects a b c) (:init (at a)) (:goal (at c)))\n";

explica::formats::Plan tiny_plan(const std::string& id) {
  explica::formats::Plan plan;
  plan.plan_id = id;
  plan.status = "solved";
  plan.problem.problem_id = "p1";
  plan.problem.domain_name = "tiny";
  plan.problem.domain_pddl = kDomain;
  plan.problem.problem_pddl = kProblem;
  plan.actions = {"(go a b)", "(go b c)"};
  return plan;
}

// A service over a journal in a scratch folder (tmpfs when there is one: every label is
// fsynced), started afresh every few thousand inputs so the journal stays small.
class Fixture {
 public:
  Fixture() {
    const fs::path shm = "/dev/shm";
    std::error_code ec;
    const fs::path base = fs::is_directory(shm, ec) ? shm : fs::temp_directory_path();
    folder_ = base / ("explica-fuzz-serve-" + std::to_string(::getpid()));
    restart();
  }
  ~Fixture() {
    service_.reset();
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
  }
  LabelingService& service() {
    if (++uses_ % 4000 == 0) restart();
    return *service_;
  }
  const std::string& token() const { return token_; }

 private:
  void restart() {
    service_.reset();
    std::error_code ignored;
    fs::remove_all(folder_, ignored);
    fs::create_directories(folder_);
    ServiceOptions options{folder_ / "labels.jsonl", {"MOVE", "WAIT"}, ViewKind::generic};
    service_ = std::make_unique<LabelingService>(std::vector{tiny_plan("p1"), tiny_plan("p2")}, options);
    token_ = service_->join("fuzz").at("token").get<std::string>();
  }
  fs::path folder_;
  std::unique_ptr<LabelingService> service_;
  std::string token_;
  std::size_t uses_ = 0;
};

void check(const ApiRequest& request, const ApiReply& reply) {
  const Json body = Json::parse(reply.body, nullptr, false);
  if (body.is_discarded()) {
    std::fprintf(stderr, "fuzz: %s %s answered a body that is not JSON\n", request.method.c_str(), request.path.c_str());
    std::abort();
  }
  const int s = reply.status;
  if (s != 200 && s != 400 && s != 401 && s != 404 && s != 409) {
    std::fprintf(stderr, "fuzz: %s %s answered %d: %s\n", request.method.c_str(), request.path.c_str(), reply.status,
                 reply.body.c_str());
    std::abort();
  }
  if (request.path == "/api/labels" && reply.status == 200) {
    const Json sent = Json::parse(request.body, nullptr, false);
    if (sent.is_discarded() || !sent.is_object() || !sent.contains("step") || !sent.at("step").is_number_integer()) {
      std::fprintf(stderr, "fuzz: a label was saved from a body whose step is not an exact integer\n");
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture;
  const std::string body(explica::fuzz::as_text(data, size));
  LabelingService& service = fixture.service();
  const std::string auth = "Bearer " + fixture.token();
  for (const auto& [method, path] : {std::pair{"POST", "/api/join"}, {"PUT", "/api/labels"}, {"POST", "/api/finish"}}) {
    const ApiRequest request{method, path, auth, body};
    try {
      check(request, handle_api_request(service, request));
    } catch (const std::exception& e) {
      // handle_api_request answers every refusal itself; only bad_alloc passes through.
      explica::fuzz::other_exception(e);
    }
  }
  return 0;
}
