#include "formats/record_file_stream.hpp"

#include <cstdio>

#ifndef EXPLICA_WRITER_VERSION
#error "EXPLICA_WRITER_VERSION comes from CMake"
#endif

namespace explica::formats {
namespace {

std::string hex64(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}

}  // namespace

std::string writer_version() { return EXPLICA_WRITER_VERSION; }

void check_header_matches(const RecordFileReader& reader, std::string_view type_name, std::uint32_t version,
                          std::uint64_t hash) {
  const FileHeader& h = reader.header();
  auto fail = [&](const std::string& what) { throw RecordFileError(reader.path_string(), RecordFilePlace{}, what); };
  if (h.record_type != type_name)
    fail("holds " + h.record_type + " records, expected " + std::string(type_name) + " records");
  if (h.schema_version != version)
    fail("unknown schema version " + std::to_string(h.schema_version) + " of " + h.record_type + " (this build reads version " +
         std::to_string(version) + ")");
  if (h.schema_hash != hash)
    fail("schema hash mismatch: " + h.record_type + " version " + std::to_string(version) + " was written by '" +
         h.writer_version + "' with another definition of the type than this build's (file hash " +
         hex64(h.schema_hash) + ", this build " + hex64(hash) + ")");
}

}  // namespace explica::formats
