// explica worker: a long-running process that runs the shards `explica run --distributed`
// coordinators hand it over DDS (pipelines/distributed/worker_loop.hpp).
#include <chrono>
#include <memory>

#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/dds/dds_error.hpp"
#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/distributed/worker_loop.hpp"
#include "pipelines/security/key_material.hpp"
#include "pipelines/security/secure_participant.hpp"

namespace explica::cli {
namespace {

const CommandRegistration registration(65, [](CLI::App& app, int& exit_code) {
  auto o = std::make_shared<distributed::WorkerOptions>();
  auto lease_seconds = std::make_shared<double>(2.0);
  auto secure = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "worker",
      "Join a DDS domain and run the steps and shards that `explica run PIPELINE --distributed` hands out, any stage "
      "kind, until SIGINT/SIGTERM (then unfinished shards go back to the coordinator and it exits 0). Inputs and "
      "outputs travel over DDS; no shared file system is needed. Refuses work from a coordinator of another explica "
      "or schema version. Cyclone config: $CYCLONEDDS_URI, default explica's loopback config. Exit 0 after a "
      "signal (128 + its number if it could not leave within 5 s; a second signal leaves at once), 2 on a DDS "
      "failure");
  cmd->add_option("--domain", o->domain_id, "DDS domain id, 0..230 (the coordinator's --domain; default 0)")
      ->check(pipelines::flag_check(pipelines::integer_parameter("domain", 0, dds::kMaxDomainId, "0", "DDS domain"),
                                    "--domain"));
  cmd->add_option("--threads", o->threads,
                  "threads of each record-wise shard's stage (0 = one per core; default 0); whole-input steps such "
                  "as train keep their own threads parameter")
      ->check(pipelines::flag_check(pipelines::integer_parameter("threads", 0, 1024, "0", "threads"), "--threads"));
  cmd->add_option("--name", o->name, "this worker's name in messages (default HOST-PID)");
  cmd->add_option("--lease", *lease_seconds,
                  "liveliness lease, seconds: a coordinator gives this worker's shards to others this long after "
                  "it stops being heard (default 2)")
      ->check(pipelines::flag_check(pipelines::real_parameter("lease", 0.2, 3600, "2", "seconds"), "--lease"));
  cmd->add_option("--secure", *secure,
                  "DDS Security with this worker identity folder (`explica dds keys init DIR --hosts NAME:worker`): "
                  "only coordinators of the same key folder reach it, and it may read work and inputs and write "
                  "results but never hand out work");
  on_run(cmd, exit_code, [o, lease_seconds, secure] {
    o->lease = std::chrono::milliseconds(static_cast<std::int64_t>(*lease_seconds * 1000));
    try {
      if (!secure->empty()) security::use_secure_identity(*secure, "explica worker", "worker");
    } catch (const security::SecurityError& e) {
      throw InputError(std::string("--secure: ") + e.what());
    }
    try {
      return distributed::run_worker(*o);
    } catch (const dds::DdsTransportError& e) {
      throw InputError(std::string("worker: ") + e.what());
    }
  });
});

}  // namespace
}  // namespace explica::cli
