// The environment variables explica reads and their checks (environment.hpp).
#include "pipelines/catalog/environment.hpp"

#include <cstdlib>
#include <stdexcept>

#include "pipelines/dds/dds_stream_options.hpp"
#include "pipelines/errors/errors.hpp"

namespace explica::pipelines {
namespace {

EnvironmentVariable integer(const char* name, std::int64_t min, std::uint64_t max, const char* help) {
  return {integer_parameter(name, min, max, "", help), false};
}
EnvironmentVariable real(const char* name, double min, double max, bool min_excluded, const char* help) {
  ParameterSpec spec = real_parameter(name, min, max, "", help);
  spec.min_excluded = min_excluded;
  return {spec, false};
}
EnvironmentVariable text(const char* name, const char* help) { return {text_parameter(name, "", help), false}; }

const EnvironmentVariable* find_variable(const std::string& name) {
  for (const auto& v : environment_variables())
    if (v.spec.name == name) return &v;
  return nullptr;
}

// The value a spec checks: text as text for Text specs, else read as -p reads a value.
std::optional<std::string> problem_of(const EnvironmentVariable& v, const std::string& value) {
  if (v.presence_only) return std::nullopt;
  const formats::Json json =
      v.spec.type == ParameterSpec::Type::Text ? formats::Json(value) : parameter_value_from_text(value);
  return v.spec.problem(json);
}

std::optional<std::string> checked(const EnvironmentVariable& v) {
  const char* value = std::getenv(v.spec.name.c_str());
  if (!value || !*value) return std::nullopt;
  if (const auto why = problem_of(v, value))
    throw cli::InputError("environment variable " + v.spec.name + " = " + shown_value(formats::Json(value)) + ": " +
                          *why);
  return std::string(value);
}

}  // namespace

const std::vector<EnvironmentVariable>& environment_variables() {
  static const std::vector<EnvironmentVariable> table = {
      // Slurm's, in the jobs of `explica run --slurm` (pipelines/slurm/).  The shard bound is the
      // --shard flag's.
      integer("SLURM_ARRAY_TASK_ID", 0, std::uint64_t{1} << 40, "the shard of `explica slurm-task` without --shard"),
      integer("SLURM_CPUS_PER_TASK", 1, 65536, "the threads of a Slurm task's stage (its allocation's CPUs)"),
      // DDS streams (pipelines/dds/dds_stream_options.hpp, endpoints/dds_endpoints.cpp).
      integer("EXPLICA_DDS_DOMAIN", 0, dds::kMaxDomainId, "DDS domain id of dds:// endpoints (default 0)"),
      integer("EXPLICA_DDS_READERS", 1, 1000, "readers a DDS writer waits for (default 1)"),
      real("EXPLICA_DDS_TIMEOUT", 0, 86400, true, "seconds a DDS stream waits for the other side (default 30)"),
      integer("EXPLICA_DDS_BATCH_BYTES", 1, dds::kMaxBatchBytes, "bytes per DDS batch (default 65536)"),
      real("EXPLICA_DDS_BATCH_LATENCY_MS", 0, static_cast<double>(dds::kMaxBatchLatency.count()) / 1000.0, false,
           "milliseconds a record may wait in a DDS batch (default 5; 0: no batching)"),
      {text_parameter("CYCLONEDDS_URI", "", "Cyclone DDS's configuration (explica's default config when unset)"), true},
      // Folders.
      text("EXPLICA_CACHE", "the shared cache folder (default OUTPUT/.cache)"),
      text("TMPDIR", "scratch folder of Slurm tasks and distributed workers (default /dev/shm, else /tmp)"),
      // Tests only: a worker that claims another build (tests/pipelines/distributed_handshake_test.cpp).
      text("EXPLICA_DISTRIBUTED_FAKE_SCHEMA", "tests only: the schema hash a worker announces"),
  };
  return table;
}

void check_environment() {
  for (const auto& v : environment_variables()) checked(v);
}

std::optional<std::string> environment_text(const std::string& name) {
  const EnvironmentVariable* v = find_variable(name);
  if (!v) throw std::logic_error("environment variable " + name + " is not declared in pipelines/catalog/environment.cpp");
  return checked(*v);
}

std::optional<std::uint64_t> environment_integer(const std::string& name) {
  const auto text = environment_text(name);
  if (!text) return std::nullopt;
  return parameter_value_from_text(*text).get<std::uint64_t>();
}

}  // namespace explica::pipelines
