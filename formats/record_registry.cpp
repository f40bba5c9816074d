#include "formats/record_registry.hpp"

#include <map>
#include <memory>
#include <mutex>

#include "formats/records.hpp"

namespace explica::formats {
namespace {

struct Registry {
  std::mutex mutex;
  // name -> schema version -> type: a build can still read the older versions it keeps.
  std::map<std::string, std::map<std::uint32_t, std::unique_ptr<RecordTypeInfo>>, std::less<>> types;
};

Registry& registry() {
  static Registry* r = [] {
    auto* created = new Registry;
    auto add = [created]<class R>(R*) {
      auto info = std::make_unique<RecordTypeInfo>(RecordTypeInfo{
          std::string(R::type_name), R::schema_version, schema_hash<R>(), schema_text<R>(),
          [](std::string_view payload) { return to_json(decode_record<R>(payload)); }});
      const std::uint32_t version = info->schema_version;
      created->types[info->name].emplace(version, std::move(info));
    };
    add(static_cast<Problem*>(nullptr));
    add(static_cast<Plan*>(nullptr));
    add(static_cast<LabeledPlan*>(nullptr));
    add(static_cast<FeatureSequence*>(nullptr));
    add(static_cast<Score*>(nullptr));
    add(static_cast<CvResult*>(nullptr));
    return created;
  }();
  return *r;
}

}  // namespace

void add_record_type_info(RecordTypeInfo info) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  auto name = info.name;
  const std::uint32_t version = info.schema_version;
  r.types[name][version] = std::make_unique<RecordTypeInfo>(std::move(info));
}

const RecordTypeInfo* find_record_type(std::string_view name) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  const auto it = r.types.find(name);
  return it == r.types.end() || it->second.empty() ? nullptr : it->second.rbegin()->second.get();
}

const RecordTypeInfo* find_record_type(std::string_view name, std::uint32_t schema_version) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  const auto it = r.types.find(name);
  if (it == r.types.end()) return nullptr;
  const auto version = it->second.find(schema_version);
  return version == it->second.end() ? nullptr : version->second.get();
}

const RecordTypeInfo& known_record_type(const RecordFileReader& reader) {
  const auto& header = reader.header();
  const auto* newest = find_record_type(header.record_type);
  if (!newest) reader.fail("unknown record type '" + header.record_type + "'", false);
  const auto* info = find_record_type(header.record_type, header.schema_version);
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

std::vector<const RecordTypeInfo*> record_types() {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<const RecordTypeInfo*> out;
  for (const auto& [name, versions] : r.types)
    for (const auto& [version, info] : versions) out.push_back(info.get());
  return out;
}

}  // namespace explica::formats
