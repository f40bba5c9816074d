// Fuzz target: tasks file text -> the tasks-file reader (pipelines' read_tasks_file, as the label
// stage's tasks_file, `labels import --tasks` and `explica serve --tasks` read one: through the
// one file reader, then stages::parse_task_set), the set resolved against a public goal and asked
// for the task of each goal atom; and the same text as `serve --tasks` names (parse_task_names).
// cli::InputError / std::invalid_argument ("FILE:LINE: ...") are the expected answers to a bad
// text.  Checked besides crashes: a name the reader accepts follows the task-name rule.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pipelines/errors/errors.hpp"
#include "pipelines/stage_adapters/adapter_list.hpp"
#include "stages/task_set.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

void require_task_name_rule(const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (n.empty() || n == "START" || n == "-" || n.find_first_of("+>|, \t") != std::string::npos) {
      std::fprintf(stderr, "fuzz: a task name against the rule was accepted: '%s'\n", n.c_str());
      std::abort();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica;
  static fuzz::ScratchFile file("tasks_file_fuzz.tasks");
  const std::string text(fuzz::as_text(data, size));
  try {
    const std::string read = pipelines::read_tasks_file(file.write(text).string());
    stages::TaskSet set = stages::parse_task_set(read, "domain.tasks");
    const std::vector<std::string> goal = {"(at ball1 roomb)", "(at ball2 roomb)", "(carry ball3 left)",
                                           "(at-robby rooma)", "(weird)"};
    set.resolve(goal);
    require_task_name_rule(set.names);
    for (const auto& atom : goal) {
      const std::size_t k = set.task_of_atom(atom);
      if (k != stages::TaskSet::npos && k >= set.names.size()) {
        std::fprintf(stderr, "fuzz: task index %zu of %zu tasks\n", k, set.names.size());
        std::abort();
      }
      (void)set.task_name_of_atom(atom);
    }
  } catch (const cli::InputError&) {
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    fuzz::other_exception(e);
  }
  try {
    require_task_name_rule(stages::parse_task_names(text, "--tasks").names);
  } catch (const std::invalid_argument&) {
  } catch (const std::exception& e) {
    fuzz::other_exception(e);
  }
  return 0;
}
