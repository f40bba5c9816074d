// One Slurm task of a --slurm run (see slurm_task.hpp).
#include "pipelines/slurm/slurm_task.hpp"

#include <fmt/core.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdlib>
#include <random>
#include <stdexcept>

#include "formats/record_file_reader.hpp"
#include "formats/record_file_writer.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "pipelines/sharding/shard_files.hpp"

namespace explica::slurm {

namespace fs = std::filesystem;

nlohmann::json to_json(const TaskSpec& spec) {
  nlohmann::json shards = nlohmann::json::array();
  for (const auto& s : spec.shards) shards.push_back({{"parameters", s.parameters}, {"first", s.first}, {"count", s.count}});
  return {{"stage", spec.stage},
          {"header_parameters", spec.header_parameters},
          {"inputs", spec.inputs},
          {"sharded_role", spec.sharded_role},
          {"use_allocation_threads", spec.use_allocation_threads},
          {"shards", shards}};
}

TaskSpec task_spec_from_json(const nlohmann::json& j) {
  TaskSpec spec;
  spec.stage = j.at("stage").get<std::string>();
  spec.header_parameters = j.at("header_parameters").get<std::string>();
  spec.inputs = j.at("inputs").get<std::map<std::string, std::string>>();
  spec.sharded_role = j.at("sharded_role").get<std::string>();
  spec.use_allocation_threads = j.at("use_allocation_threads").get<bool>();
  for (const auto& s : j.at("shards"))
    spec.shards.push_back({s.at("parameters"), s.at("first").get<std::uint64_t>(), s.at("count").get<std::uint64_t>()});
  return spec;
}

fs::path shard_file(const fs::path& work, std::size_t shard) { return work / fmt::format("shard-{}.rec", shard); }

namespace {

// Records [first, first + count) of `input` into `output`, with the input's header.
void cut_records(const fs::path& input, const fs::path& output, std::uint64_t first, std::uint64_t count) {
  formats::RecordFileReader reader(input);
  formats::RecordFileWriter writer(output, reader.header());
  std::string_view payload;
  std::uint64_t index = 0;
  while (index < first + count && reader.next(payload)) {
    if (index >= first) writer.append(payload);
    ++index;
  }
  if (index < first + count)
    throw std::runtime_error(fmt::format("{}: has {} records, the shard wants [{}, {})", input.string(), index, first,
                                         first + count));
  writer.commit();
}

// A node-local scratch folder (memory when it can: the record writer fsyncs every file).
fs::path scratch_folder() {
  const char* tmpdir = std::getenv("TMPDIR");
  std::error_code ec;
  const fs::path base = (!tmpdir || !*tmpdir) && fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
                            ? fs::path("/dev/shm")
                            : fs::temp_directory_path();
  std::random_device rd;
  return base / fmt::format("explica-slurm-task-{}-{:08x}", ::getpid(), rd());
}

}  // namespace

void run_slurm_task(const fs::path& spec_path, std::size_t index) {
  const TaskSpec spec = task_spec_from_json(nlohmann::json::parse(sharding::read_file_bytes(spec_path)));
  if (index >= spec.shards.size())
    throw std::runtime_error(fmt::format("{}: shard {} of {}", spec_path.string(), index, spec.shards.size()));
  const fs::path work = spec_path.parent_path();
  const fs::path output = shard_file(work, index);
  if (fs::exists(output)) {  // finished by an earlier attempt: never redone
    fmt::print(stderr, "explica slurm-task: {} is there already\n", output.string());
    return;
  }
  const pipelines::StageKind* kind = pipelines::find_stage_kind(spec.stage);
  if (!kind) throw std::runtime_error("this explica has no stage kind '" + spec.stage + "'");
  const TaskShard& shard = spec.shards[index];
  pipelines::StageRun run{{}, pipelines::Endpoint{pipelines::Endpoint::Kind::File, output.string()},
                          pipelines::StageParameters(kind->name, {}), spec.header_parameters};
  const fs::path scratch = scratch_folder();
  struct RemoveScratch {
    fs::path path;
    ~RemoveScratch() {
      std::error_code ignored;
      fs::remove_all(path, ignored);
    }
  } remove_scratch{scratch};
  for (const auto& [role, path] : spec.inputs) {
    std::string location = path;
    if (role == spec.sharded_role) {
      fs::create_directories(scratch);
      location = (scratch / (role + ".rec")).string();
      cut_records(path, location, shard.first, shard.count);
    }
    run.inputs[role] = pipelines::Endpoint{pipelines::Endpoint::Kind::File, location};
  }
  // `threads` is no part of a run's identity (the runner's -j changes it too): the allocation's
  // CPUs are what this task may use.
  nlohmann::json parameters = shard.parameters;
  const char* cpus = std::getenv("SLURM_CPUS_PER_TASK");
  if (spec.use_allocation_threads && cpus && std::atoi(cpus) > 0)
    for (const auto& p : kind->parameters)
      if (p.name == "threads") parameters["threads"] = std::atoi(cpus);
  run.parameters = pipelines::StageParameters(kind->name, parameters, kind->parameters);
  kind->run(run);
  const auto footer = formats::RecordFileReader::read_header_and_footer(output).second;
  // The peak is what the coordinator's default --mem for the step's next run is measured from.
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  fmt::print(stderr, "explica slurm-task: {} shard {}/{} done: {} records, content {}, peak memory {} kB\n", spec.stage,
             index + 1, spec.shards.size(), footer.record_count, footer.content_hash, usage.ru_maxrss);
}

}  // namespace explica::slurm
