// Fuzz target: label file text -> the JSON Lines reader and the CSV reader (formats/label_files.hpp).
// LabelFileError (file:line) is the expected answer to a broken input.  What a reader accepts
// must survive a round trip: written back in the same format and read again, it gives the same
// plans (a label export a user cannot import again is a bug, not a clean error).
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "formats/label_files.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

void read_and_round_trip(const std::string& text, explica::formats::LabelFileFormat format) {
  using namespace explica::formats;
  std::istringstream in(text);
  const auto plans = read_labels(in, format, "labels");
  std::ostringstream out;
  write_labels(out, plans, format);
  std::istringstream again(out.str());
  std::vector<PlanLabels> reread;
  try {
    reread = read_labels(again, format, "rewritten");
  } catch (const LabelFileError& e) {
    std::fprintf(stderr, "fuzz: written labels do not read back: %s\n%s\n", e.what(), out.str().c_str());
    std::abort();
  }
  if (reread != plans) {
    std::fprintf(stderr, "fuzz: labels differ after a round trip:\n%s\n", out.str().c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::formats;
  const std::string text(explica::fuzz::as_text(data, size));
  for (const LabelFileFormat format : {LabelFileFormat::json_lines, LabelFileFormat::csv}) {
    try {
      read_and_round_trip(text, format);
    } catch (const LabelFileError&) {
    } catch (const std::exception& e) {
      explica::fuzz::other_exception(e);
    }
  }
  return 0;
}
