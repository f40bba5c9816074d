// Fuzz target: record file bytes -> RecordFileReader -> every record decoded with the schema the
// header names, as `explica records verify` does; and the same bytes decoded directly as the
// payload of every record type in the registry (formats/record_registry.hpp), so that the
// payload decoders are reached without the fuzzer having to forge framing CRCs and hashes.
// The registry is the explica binary's, every type of stages/record_types.hpp (CrfModel in both
// schema versions, Selection).  RecordFileError (file,
// record, byte offset) and DecodeError are the expected answers to a broken input.
#include <cstdint>
#include <string>
#include <string_view>

#include "formats/binary_codec.hpp"
#include "formats/record_file_reader.hpp"
#include "stages/record_types.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {

void read_file(const std::filesystem::path& path) {
  using namespace explica::formats;
  RecordFileReader reader(path);
  const RecordTypeInfo* info = explica::stages::record_types().find(reader.header().record_type, reader.header().schema_version);
  std::string_view payload;
  while (reader.next(payload)) {
    if (!info || info->schema_hash != reader.header().schema_hash) continue;  // verify refuses; framing still read
    try {
      (void)info->payload_to_json(payload);
    } catch (const DecodeError& e) {
      reader.fail(std::string("does not decode as ") + info->name + ": " + e.what());
    }
  }
  (void)reader.footer().record_count;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace explica::formats;
  static explica::fuzz::ScratchFile scratch("record.rec");
  const std::string_view bytes = explica::fuzz::as_text(data, size);
  try {
    read_file(scratch.write(bytes));
  } catch (const RecordFileError&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  try {
    (void)RecordFileReader::read_header_and_footer(scratch.path());
  } catch (const RecordFileError&) {
  } catch (const std::exception& e) {
    explica::fuzz::other_exception(e);
  }
  for (const RecordTypeInfo* info : explica::stages::record_types().all()) {
    try {
      (void)info->payload_to_json(bytes);
    } catch (const DecodeError&) {
    } catch (const std::exception& e) {
      explica::fuzz::other_exception(e);
    }
  }
  return 0;
}
