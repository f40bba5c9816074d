#pragma once
// Record types known at run time, by name: `explica records cat/verify` decode any file with it.
// The built-in types of records.hpp are always there; other layers add theirs (the CRF model)
// with add_record_type<R>() before use, and the older schema versions they still read.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/binary_codec.hpp"
#include "formats/json_view.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/schema.hpp"

namespace explica::formats {

struct RecordTypeInfo {
  std::string name;
  std::uint32_t schema_version = 0;
  std::uint64_t schema_hash = 0;
  std::string schema_text;
  std::function<Json(std::string_view payload)> payload_to_json;  // throws DecodeError
};

void add_record_type_info(RecordTypeInfo info);
// The newest schema version of a type, or nullptr.
const RecordTypeInfo* find_record_type(std::string_view name);
// Exactly this version (older ones are registered where a build still reads them), or nullptr.
const RecordTypeInfo* find_record_type(std::string_view name, std::uint32_t schema_version);
// Every type and version, by name then version.
std::vector<const RecordTypeInfo*> record_types();

// The type of an open file, checked against this build: an unknown type, schema version or hash
// throws RecordFileError ("PATH: unknown record type 'X'", ...).
const RecordTypeInfo& known_record_type(const RecordFileReader& reader);

// A file's records decoded to JSON one at a time (`explica records cat|verify` and the Python
// module's explica.read): the field names and order of the schema.  Throws RecordFileError on the
// type (at construction) and on the first defect, naming the frame, its file offset and the record.
class JsonRecordReader {
 public:
  explicit JsonRecordReader(RecordFileReader& reader) : reader_(reader), info_(known_record_type(reader)) {}
  bool next(Json& json);  // false at the verified end
  const RecordTypeInfo& type() const { return info_; }

 private:
  RecordFileReader& reader_;
  const RecordTypeInfo& info_;
};

template <class OnRecord>
void for_each_json_record(RecordFileReader& reader, OnRecord&& on_record) {
  JsonRecordReader records(reader);
  Json json;
  while (records.next(json)) on_record(json);
}

template <RecordType R>
void add_record_type() {
  add_record_type_info(RecordTypeInfo{std::string(R::type_name), R::schema_version, schema_hash<R>(), schema_text<R>(),
                                      [](std::string_view payload) { return to_json(decode_record<R>(payload)); }});
}

}  // namespace explica::formats
