// explica slurm-task SPEC [--shard K]: what one job of `explica run --slurm` runs on a node
// (pipelines/slurm/slurm_task.hpp).  Hidden from --help: users never call it themselves.
#include <memory>

#include "pipelines/catalog/environment.hpp"
#include "pipelines/catalog/parameter_spec.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/slurm/slurm_task.hpp"

namespace explica::cli {
namespace {

const CommandRegistration registration(66, [](CLI::App& app, int& exit_code) {
  auto spec = std::make_shared<std::string>();
  auto shard = std::make_shared<long>(-1);
  auto* cmd = app.add_subcommand("slurm-task",
                                 "Run one shard of a step of `explica run --slurm` (what its Slurm jobs run; the "
                                 "coordinator writes SPEC)");
  cmd->group("");  // hidden
  cmd->add_option("SPEC", *spec, "the step's spec.json in its work folder")->required();
  cmd->add_option("--shard", *shard, "shard index (default $SLURM_ARRAY_TASK_ID)")
      ->check(pipelines::flag_check(pipelines::integer_parameter("shard", 0, std::uint64_t{1} << 40, "$SLURM_ARRAY_TASK_ID", "shard index"), "--shard"));
  on_run(cmd, exit_code, [spec, shard] {
    long k = *shard;
    if (k < 0) {
      // Checked as --shard is (catalog/environment.hpp): "abc" is an error, never shard 0.
      const auto task = pipelines::environment_integer("SLURM_ARRAY_TASK_ID");
      if (!task) throw InputError("slurm-task: no --shard and no $SLURM_ARRAY_TASK_ID (run it as a Slurm array task)");
      k = static_cast<long>(*task);
    }
    slurm::run_slurm_task(*spec, static_cast<std::size_t>(k));
    return kExitOk;
  });
});

}  // namespace
}  // namespace explica::cli
