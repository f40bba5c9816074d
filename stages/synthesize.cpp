#include "stages/synthesize.hpp"

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "planner/planner.hpp"
#include "planner/validator.hpp"

namespace explica::stages {

std::string SynthesizeParameters::planner_name() const {
  char alpha[32];
  std::snprintf(alpha, sizeof alpha, "%g", objective.alpha);
  return std::string("ff-expd-") + to_string(objective.mode) + "-a" + alpha;
}

formats::Plan synthesize_plan(const formats::Problem& problem, const crf::Model& model,
                              const SynthesizeParameters& parameters) {
  formats::Plan plan;
  plan.planner = parameters.planner_name();
  plan.plan_id = problem.problem_id + "/" + plan.planner;
  plan.problem = problem;
  std::optional<planner::Task> task;
  try {
    task = planner::load_task(problem.domain_pddl, problem.problem_id + "/domain.pddl", problem.problem_pddl,
                              problem.problem_id + "/problem.pddl");
  } catch (const planner::PddlError& e) {
    throw std::runtime_error("problem " + problem.problem_id + ": " + e.what());
  }
  ExplicabilityModel m{&model, parameters.templates, parameters.scheme, parameters.explicability,
                       parameters.predictability};
  ExplicabilityEvaluator evaluator(*task, problem.public_goal, m, parameters.objective, parameters.incremental);
  planner::EhcOptions options;
  options.limits = parameters.limits;
  planner::SearchResult r = planner::enforced_hill_climbing(*task, evaluator, options);
  plan.status = planner::to_string(r.status);
  if (r.status == planner::SearchStatus::solved) {
    plan.actions = planner::operator_names(*task, r.plan);
    plan.cost = static_cast<double>(r.cost);
  }
  plan.statistics.expansions = r.counters.expansions;
  plan.statistics.evaluations = r.counters.evaluations;
  plan.statistics.generated = r.counters.generated;
  if (parameters.record_wall_time) plan.statistics.wall_seconds = r.counters.wall_seconds;
  return plan;
}

namespace {

struct Job {
  formats::Problem problem;
  formats::Plan plan;
  bool done = false;
  std::exception_ptr error;
};

void check(const SynthesizeParameters& p) {
  if (!(p.objective.alpha >= 0)) throw std::invalid_argument("alpha must be >= 0");
  measures::make_explicability_measure(p.explicability);
  measures::make_predictability_measure(p.predictability);
}

}  // namespace

// The worker pool of the solve stage: a window of jobs in input order, emitted from the front.
void synthesize(formats::RecordSource<formats::Problem>& problems, const crf::Model& model,
                formats::RecordSink<formats::Plan>& plans, const SynthesizeParameters& parameters) {
  check(parameters);
  const unsigned workers = parameters.threads ? parameters.threads : std::max(1u, std::thread::hardware_concurrency());
  const std::size_t window_capacity = 2 * static_cast<std::size_t>(workers);

  std::mutex mutex;
  std::condition_variable work_ready, job_done;
  std::deque<std::unique_ptr<Job>> window;
  std::uint64_t window_base = 0;
  std::uint64_t next_job = 0;
  bool stopping = false;

  auto worker = [&] {
    for (;;) {
      Job* job = nullptr;
      {
        std::unique_lock lock(mutex);
        work_ready.wait(lock, [&] { return stopping || next_job < window_base + window.size(); });
        if (stopping) return;
        job = window[static_cast<std::size_t>(next_job - window_base)].get();
        ++next_job;
      }
      try {
        job->plan = synthesize_plan(job->problem, model, parameters);
      } catch (...) {
        job->error = std::current_exception();
      }
      {
        std::lock_guard lock(mutex);
        job->done = true;
      }
      job_done.notify_all();
    }
  };

  std::vector<std::thread> threads;
  auto stop_all = [&] {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    work_ready.notify_all();
    for (auto& t : threads) t.join();
    threads.clear();
  };
  for (unsigned i = 0; i < workers; ++i) threads.emplace_back(worker);

  try {
    bool input_done = false;
    for (;;) {
      while (!input_done) {
        {
          std::lock_guard lock(mutex);
          if (window.size() >= window_capacity) break;
        }
        auto job = std::make_unique<Job>();
        if (!problems.next(job->problem)) {
          input_done = true;
          break;
        }
        {
          std::lock_guard lock(mutex);
          window.push_back(std::move(job));
        }
        work_ready.notify_one();
      }
      std::unique_ptr<Job> front;
      {
        std::unique_lock lock(mutex);
        if (window.empty()) break;
        job_done.wait(lock, [&] { return window.front()->done; });
        front = std::move(window.front());
        window.pop_front();
        ++window_base;
      }
      if (front->error) std::rethrow_exception(front->error);
      plans.put(front->plan);
    }
  } catch (...) {
    stop_all();
    throw;
  }
  stop_all();
  plans.close();
}

}  // namespace explica::stages
