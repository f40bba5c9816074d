// Fuzz target: a Slurm task's spec.json text -> slurm::parse_task_spec (what `explica
// slurm-task SPEC` reads first).  A std::runtime_error naming the file ("spec.json: not JSON:
// line L, column C: ...", "spec.json: not a Slurm task spec: ...") is the expected answer; checked
// besides crashes: the message names the file, and an accepted spec survives to_json and back.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pipelines/slurm/slurm_task.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica;
  const std::string_view text = fuzz::as_text(data, size);
  try {
    const slurm::TaskSpec spec = slurm::parse_task_spec(text, "spec.json");
    const slurm::TaskSpec again = slurm::parse_task_spec(slurm::to_json(spec).dump(), "rewritten.json");
    if (again.stage != spec.stage || again.shards.size() != spec.shards.size() || again.inputs != spec.inputs) {
      std::fprintf(stderr, "fuzz: a spec differs after to_json and back\n");
      std::abort();
    }
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind("spec.json: ", 0) != 0) {
      std::fprintf(stderr, "fuzz: a spec error that does not name the file: %s\n", e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    fuzz::other_exception(e);
  }
  return 0;
}
