// crfsuite_export: FeatureSequence record files (the featurize stage's output) as CRFsuite text,
// so that `crfsuite learn` trains on exactly the data `explica train` does and the two can be
// measured side by side (tests/bench/README.md, issue 26).  One item a line, a blank line after
// each sequence; names escaped and values printed with the shortest text that reads back to the
// same double (crf/crfsuite_text.hpp format_crfsuite_item), so both tools see the same numbers.
//
//   build/tests/bench/crfsuite_export FILE... > corpus.txt
//
// Exit 2 for a bad command line or a file that is not a FeatureSequence record file.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "crf/crfsuite_text.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/records.hpp"
#include "tests/bench/bench_command_line.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Print FeatureSequence record files as CRFsuite text (for `crfsuite learn`)", "crfsuite_export"};
  std::vector<std::string> files;
  app.add_option("FILE", files, "FeatureSequence record files")->required()->check(CLI::ExistingFile);
  if (const auto code = explica::bench::parse_command_line(app, argc, argv)) return *code;
  try {
    std::string out;
    std::vector<explica::crf::NamedAttribute> attributes;
    for (const auto& file : files) {
      explica::formats::RecordFileSource<explica::formats::FeatureSequence> source(file);
      explica::formats::FeatureSequence record;
      while (source.next(record)) {
        for (const auto& item : record.items) {
          attributes.clear();
          for (const auto& a : item.attributes) attributes.push_back({a.name, a.value});
          out += explica::crf::format_crfsuite_item(item.label, attributes);
          out += '\n';
        }
        out += '\n';
        if (out.size() > (1u << 20)) {
          std::fwrite(out.data(), 1, out.size(), stdout);
          out.clear();
        }
      }
    }
    std::fwrite(out.data(), 1, out.size(), stdout);
    return std::fflush(stdout) == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crfsuite_export: %s\n", e.what());
    return explica::bench::kExitBadUsage;
  }
}
