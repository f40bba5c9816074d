// Steps as Slurm job arrays (see slurm_executor.hpp): the run's queue and signal handling here,
// each step's jobs in slurm_step.cpp.
#include "pipelines/slurm/slurm_executor.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>

#include "pipelines/slurm/slurm_queue.hpp"
#include "pipelines/slurm/slurm_step.hpp"

namespace explica::slurm {

namespace {

std::atomic<int> g_signal{0};
void on_slurm_run_signal(int s) { g_signal.store(s); }

}  // namespace

struct SlurmStepExecutor::Impl {
  SlurmOptions options;
  struct sigaction previous_int {}, previous_term {};
  RunQueue queue;

  explicit Impl(SlurmOptions o)
      : options(std::move(o)), queue(options.poll, options.max_jobs, [] { return g_signal.load() != 0; }) {
    if (options.explica.empty()) {
      std::error_code ec;
      options.explica = std::filesystem::read_symlink("/proc/self/exe", ec).string();
      if (ec) options.explica = "explica";
    }
    g_signal.store(0);
    struct sigaction action {};
    action.sa_handler = on_slurm_run_signal;
    action.sa_flags = SA_RESTART;
    sigemptyset(&action.sa_mask);
    ::sigaction(SIGINT, &action, &previous_int);
    ::sigaction(SIGTERM, &action, &previous_term);
  }

  ~Impl() {
    cancel_all();
    ::sigaction(SIGINT, &previous_int, nullptr);
    ::sigaction(SIGTERM, &previous_term, nullptr);
  }

  void cancel_all() {
    const auto ids = queue.cancel_all();
    if (ids.empty()) return;
    std::string list;
    for (const auto& id : ids) list += (list.empty() ? "" : " ") + id;
    fmt::print(stderr, "slurm: cancelled job(s) {}\n", list);
  }

  void check_signal(const std::string& step) {
    if (const int s = g_signal.load(); s != 0) {
      if (::isatty(2)) fmt::print(stderr, "\n");
      cancel_all();
      throw SlurmInterrupted(fmt::format("step {}: {}: every job of this run was cancelled (scancel); the shards that "
                                         "finished are kept, run again to resume",
                                         step, s == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)"));
    }
  }
};

SlurmStepExecutor::SlurmStepExecutor(SlurmOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
SlurmStepExecutor::~SlurmStepExecutor() = default;

nlohmann::json SlurmStepExecutor::execute(const pipelines::StageKind& kind, pipelines::StageRun& run,
                                          const pipelines::StepExecution& step) {
  SlurmStep jobs(impl_->options, impl_->queue, kind, run, step, [this, &step] { impl_->check_signal(step.step_id); });
  return jobs.run();
}

bool SlurmStepExecutor::interrupted() const { return g_signal.load() != 0; }

}  // namespace explica::slurm
