#pragma once
// Record types known at run time, by name: `explica records cat|verify|schema`, `explica dds
// send|receive`, the distributed handshake's schema fingerprint and the Python module decode any
// file with a RecordTypeRegistry.  This layer only provides the registry; which types exist is
// listed once, in stages/record_types.hpp (the lowest layer that sees every record type's
// definition: formats' own, crf's CrfModel, stages' Selection), whose record_types() is the one
// registry every consumer reads.  A registry is filled once, then only read.
//
// What a type says of itself, besides its name, schema version and fields (all optional static
// members of the record struct, read here so that no consumer keeps a list of types):
//   static constexpr bool made_by_users = true;            a pipeline input people may write
//                                                           themselves (explica.RecordWriter)
//   static constexpr std::string_view action_labels = "/labels";  JSON pointers of its arrays with
//   static constexpr std::string_view action_names = "/actions";  one entry per action (labels:
//                                                           a_0..a_N, names: a_1..a_N), for
//                                                           per-action tables (to_dataframe)
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "formats/binary_codec.hpp"
#include "formats/json_view.hpp"
#include "formats/record_file_reader.hpp"
#include "formats/record_file_stream.hpp"
#include "formats/schema.hpp"

namespace explica::formats {

struct RecordTypeInfo {
  std::string name;
  std::uint32_t schema_version = 0;
  std::uint64_t schema_hash = 0;
  std::string schema_text;
  std::function<Json(std::string_view payload)> payload_to_json;  // throws DecodeError
  std::function<std::string(const Json& json)> json_to_payload;   // throws DecodeError
  bool made_by_users = false;
  std::string action_labels, action_names;  // JSON pointers, or empty
  // The header a file of this type gets (header_for<R>'s, by name).
  FileHeader header(std::string parameters_json) const;
};

template <RecordType R>
RecordTypeInfo record_type_info() {
  RecordTypeInfo info{std::string(R::type_name), R::schema_version, schema_hash<R>(), schema_text<R>(),
                      [](std::string_view payload) { return to_json(decode_record<R>(payload)); },
                      [](const Json& json) {
                        std::string payload;
                        encode_record(from_json<R>(json), payload);
                        return payload;
                      }};
  if constexpr (requires { R::made_by_users; }) info.made_by_users = R::made_by_users;
  if constexpr (requires { R::action_labels; }) info.action_labels = R::action_labels;
  if constexpr (requires { R::action_names; }) info.action_names = R::action_names;
  return info;
}

class RecordTypeRegistry {
 public:
  void add(RecordTypeInfo info);
  template <RecordType R>
  void add() {
    add(record_type_info<R>());
  }
  // The newest schema version of a type, or nullptr.
  const RecordTypeInfo* find(std::string_view name) const;
  // Exactly this version (older ones are registered where a build still reads them), or nullptr.
  const RecordTypeInfo* find(std::string_view name, std::uint32_t schema_version) const;
  // Every type and version, by name then version.
  std::vector<const RecordTypeInfo*> all() const;
  // The newest version of each type, in the order they were first added (the list's order).
  std::vector<const RecordTypeInfo*> newest_in_order() const;
  // The type of an open file, checked against this registry: an unknown type, schema version or
  // hash throws RecordFileError ("PATH: unknown record type 'X'", ...).
  const RecordTypeInfo& known(const RecordFileReader& reader) const;

 private:
  // name -> schema version -> type: a build can still read the older versions it keeps.
  std::map<std::string, std::map<std::uint32_t, std::unique_ptr<RecordTypeInfo>>, std::less<>> types_;
  std::vector<std::string> order_;
};

// A file's records decoded to JSON one at a time (`explica records cat|verify` and the Python
// module's explica.read): the field names and order of the schema.  Throws RecordFileError on the
// type (at construction) and on the first defect, naming the frame, its file offset and the record.
class JsonRecordReader {
 public:
  JsonRecordReader(const RecordTypeRegistry& types, RecordFileReader& reader)
      : reader_(reader), info_(types.known(reader)) {}
  bool next(Json& json);  // false at the verified end
  const RecordTypeInfo& type() const { return info_; }

 private:
  RecordFileReader& reader_;
  const RecordTypeInfo& info_;
};

template <class OnRecord>
void for_each_json_record(const RecordTypeRegistry& types, RecordFileReader& reader, OnRecord&& on_record) {
  JsonRecordReader records(types, reader);
  Json json;
  while (records.next(json)) on_record(json);
}

}  // namespace explica::formats
