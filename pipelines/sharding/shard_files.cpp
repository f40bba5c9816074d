// Record files <-> shard bytes (see shard_files.hpp).
#include "pipelines/sharding/shard_files.hpp"

#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>
#include <stdexcept>

#include "formats/output_files.hpp"
#include "formats/record_file_writer.hpp"

namespace explica::sharding {

std::string header_to_json(const formats::FileHeader& h) {
  nlohmann::json j = {{"format_version", h.format_version}, {"record_type", h.record_type},
                      {"schema_version", h.schema_version}, {"schema_hash", h.schema_hash},
                      {"schema_text", h.schema_text},       {"writer_version", h.writer_version},
                      {"parameters", h.parameters}};
  return j.dump();
}

formats::FileHeader header_from_json(const std::string& json) {
  const auto j = nlohmann::json::parse(json);
  formats::FileHeader h;
  h.format_version = j.at("format_version").get<std::uint32_t>();
  h.record_type = j.at("record_type").get<std::string>();
  h.schema_version = j.at("schema_version").get<std::uint32_t>();
  h.schema_hash = j.at("schema_hash").get<std::uint64_t>();
  h.schema_text = j.at("schema_text").get<std::string>();
  h.writer_version = j.at("writer_version").get<std::string>();
  h.parameters = j.at("parameters").get<std::string>();
  return h;
}

void append_frame(std::string& frames, std::string_view payload) {
  const auto length = static_cast<std::uint32_t>(payload.size());  // little-endian host (binary_codec.hpp)
  frames.append(reinterpret_cast<const char*>(&length), sizeof length);
  frames.append(payload);
}

void for_each_frame(std::string_view frames, const std::function<void(std::string_view)>& each) {
  std::size_t pos = 0;
  while (pos < frames.size()) {
    std::uint32_t length = 0;
    if (frames.size() - pos < sizeof length) throw std::runtime_error("a shard's records are cut short");
    std::memcpy(&length, frames.data() + pos, sizeof length);
    pos += sizeof length;
    if (frames.size() - pos < length) throw std::runtime_error("a shard's records are cut short");
    each(frames.substr(pos, length));
    pos += length;
  }
}

std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_record_file(const std::filesystem::path& path, const formats::FileHeader& header, std::string_view frames) {
  formats::RecordFileWriter writer(path, header);
  for_each_frame(frames, [&](std::string_view payload) { writer.append(payload); });
  writer.commit();
}

}  // namespace explica::sharding
