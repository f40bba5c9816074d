// Fuzz target: a JSON object of stage parameters -> every stage kind's parameter reading
// (pipelines/stage_adapters/*: StageParameters get/require/finish and the checks each adapter
// makes).  Each kind is run with no inputs and an output path under a regular file, so that it
// stops with an error right after its parameters are read and checked (its first input, or
// the output, cannot be opened): no stage does real work.  `manifest_file` is dropped, since
// it names a file to read.  cli::InputError naming the stage and the parameter is the expected
// answer to a bad parameter; any other std::exception also ends in a clean exit 2.
#include <cstdint>
#include <filesystem>
#include <string>

#include "formats/json_view.hpp"
#include "pipelines/commands/command_registry.hpp"
#include "pipelines/catalog/stage_catalog.hpp"
#include "tests/fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::pipelines;
  using explica::formats::Json;
  static explica::fuzz::ScratchFile blocker("not-a-folder");
  static const bool made = [] {
    blocker.write("a regular file: the stages' output folder cannot be created under it\n");
    return true;
  }();
  (void)made;
  const std::string_view text = explica::fuzz::as_text(data, size);
  Json parameters = Json::parse(text.begin(), text.end(), nullptr, false);
  if (parameters.is_discarded()) return 0;
  // Parameters naming the user's files (generate's manifest, import_problems' domain): the fuzzer
  // must not make the stages read arbitrary files of the machine.
  if (parameters.is_object()) {
    parameters.erase("manifest_file");
    parameters.erase("domain_file");
  }
  for (const StageKind* kind : stage_kinds()) {
    try {
      StageRun run{{}, Endpoint{Endpoint::Kind::File, (blocker.path() / "out.rec").string()},
                   StageParameters(kind->name, parameters), parameters.dump()};
      kind->run(run);
    } catch (const explica::cli::InputError&) {
    } catch (const std::filesystem::filesystem_error&) {
      // the blocked output folder: the parameters were accepted
    } catch (const std::exception& e) {
      explica::fuzz::other_exception(e);
    }
  }
  return 0;
}
