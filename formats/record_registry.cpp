#include "formats/record_registry.hpp"

#include <algorithm>

namespace explica::formats {

FileHeader RecordTypeInfo::header(std::string parameters_json) const {
  FileHeader h;
  h.record_type = name;
  h.schema_version = schema_version;
  h.schema_hash = schema_hash;
  h.schema_text = schema_text;
  h.writer_version = writer_version();
  h.parameters = std::move(parameters_json);
  return h;
}

void RecordTypeRegistry::add(RecordTypeInfo info) {
  auto name = info.name;
  const std::uint32_t version = info.schema_version;
  if (std::find(order_.begin(), order_.end(), name) == order_.end()) order_.push_back(name);
  types_[name][version] = std::make_unique<RecordTypeInfo>(std::move(info));
}

const RecordTypeInfo* RecordTypeRegistry::find(std::string_view name) const {
  const auto it = types_.find(name);
  return it == types_.end() || it->second.empty() ? nullptr : it->second.rbegin()->second.get();
}

const RecordTypeInfo* RecordTypeRegistry::find(std::string_view name, std::uint32_t schema_version) const {
  const auto it = types_.find(name);
  if (it == types_.end()) return nullptr;
  const auto version = it->second.find(schema_version);
  return version == it->second.end() ? nullptr : version->second.get();
}

std::vector<const RecordTypeInfo*> RecordTypeRegistry::all() const {
  std::vector<const RecordTypeInfo*> out;
  for (const auto& [name, versions] : types_)
    for (const auto& [version, info] : versions) out.push_back(info.get());
  return out;
}

std::vector<const RecordTypeInfo*> RecordTypeRegistry::newest_in_order() const {
  std::vector<const RecordTypeInfo*> out;
  for (const auto& name : order_) out.push_back(find(name));
  return out;
}

const RecordTypeInfo& RecordTypeRegistry::known(const RecordFileReader& reader) const {
  const auto& header = reader.header();
  const auto* newest = find(header.record_type);
  if (!newest) reader.fail("unknown record type '" + header.record_type + "'", false);
  const auto* info = find(header.record_type, header.schema_version);
  if (!info)
    reader.fail("unknown schema version " + std::to_string(header.schema_version) + " of " + newest->name +
                    " (this build reads version " + std::to_string(newest->schema_version) + ")",
                false);
  if (info->schema_hash != header.schema_hash) reader.fail("schema hash of " + info->name + " differs from this build's", false);
  return *info;
}

bool JsonRecordReader::next(Json& json) {
  std::string_view payload;
  if (!reader_.next(payload)) return false;
  try {
    json = info_.payload_to_json(payload);
  } catch (const DecodeError& e) {
    reader_.fail(std::string("does not decode as ") + info_.name + ": " + e.what());
  }
  return true;
}

}  // namespace explica::formats
