#pragma once
// Slurm's commands as the coordinator calls them: sbatch to submit, squeue for the state of jobs
// and array tasks, scontrol for a finished job's exit code and reason, scancel to cancel.  No
// sacct: accounting is often off on clusters (and is off in the tests), so a job's state comes
// from squeue (which lists finished jobs for MinJobAge seconds, 300 by default) and scontrol.
// A task that squeue no longer lists has ended; whether it succeeded is read from its output
// (the shard file it renames into place), never from Slurm alone.
#include <map>
#include <string>
#include <vector>

namespace explica::slurm {

struct ProgramResult {
  int status = -1;  // exit code; 127 when the program could not be started
  std::string out, err;
};

// Runs argv[0] (looked up in PATH) with argv, without a shell; stdout and stderr captured.
ProgramResult run_program(const std::vector<std::string>& argv);

// One line of squeue: an array task "JOB_TASK" (or a plain job id), its state and reason.
struct TaskState {
  std::string state;      // PENDING, RUNNING, COMPLETED, FAILED, CANCELLED, TIMEOUT, OUT_OF_MEMORY, ...
  std::string reason;     // Slurm's: Priority, Resources, BeginTime, NodeDown, NonZeroExitCode, ...
  std::string node;       // where it runs or ran; empty while pending
  unsigned restarts = 0;  // times Slurm requeued it (a node failure, scontrol requeue)
  std::string exit_code;  // "3:0" (code:signal) once it ended, as scontrol prints it
};

// The state of every task of these jobs squeue still lists (--states=all, arrays one task a line).
// Throws std::runtime_error when squeue itself fails for another reason than unknown job ids.
std::map<std::string, TaskState> query_tasks(const std::vector<std::string>& job_ids);

// Whether a state means the task no longer runs.
bool is_final_state(const std::string& state);

// `scontrol show job ID` as key=value pairs (JobState, Reason, ExitCode, StdOut, NodeList, ...);
// empty when Slurm no longer knows the job.
std::map<std::string, std::string> show_job(const std::string& id);

// The cluster's MaxArraySize (`scontrol show config`): array task indices must stay below it.
// Slurm's default, 1001, when scontrol does not say.
std::size_t max_array_size();

// scancel of these job ids (whole arrays or tasks); errors are ignored (the job may have ended).
void cancel_jobs(const std::vector<std::string>& ids);

}  // namespace explica::slurm
