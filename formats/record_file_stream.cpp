#include "formats/record_file_stream.hpp"

#ifndef EXPLICA_WRITER_VERSION
#error "EXPLICA_WRITER_VERSION comes from CMake"
#endif

namespace explica::formats {

std::string writer_version() { return EXPLICA_WRITER_VERSION; }

void check_header_matches(const RecordFileReader& reader, std::string_view type_name, std::uint32_t version,
                          std::uint64_t hash) {
  const FileHeader& h = reader.header();
  auto fail = [&](const std::string& what) { throw RecordFileError(reader.path_string(), -1, 0, what); };
  if (h.record_type != type_name)
    fail("holds " + h.record_type + " records, expected " + std::string(type_name));
  if (h.schema_version != version)
    fail("unknown schema version " + std::to_string(h.schema_version) + " of " + h.record_type + " (this build reads version " +
         std::to_string(version) + ")");
  if (h.schema_hash != hash)
    fail("schema hash of " + h.record_type + " differs from this build's: written by '" + h.writer_version +
         "' with another definition of version " + std::to_string(version));
}

}  // namespace explica::formats
