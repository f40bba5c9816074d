#pragma once
// Record files <-> the bytes a shard carries (over DDS, pipelines/distributed/; the Slurm tasks of
// pipelines/slurm/ use the same framing and atomic writes).  Over DDS no shared file system is assumed: the
// coordinator reads a step's inputs and sends their records (or whole files), a worker rebuilds
// the shard's input files in a private temporary folder, runs the stage there and sends back the
// output's records (or the whole output file), and the coordinator writes the step's output with
// formats::RecordFileWriter — the same writer, header and framing a local run uses, so the bytes
// are the same.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include "formats/record_file_format.hpp"

namespace explica::sharding {

std::string header_to_json(const formats::FileHeader& header);
formats::FileHeader header_from_json(const std::string& json);

// Frames: u32 little-endian length, then the payload (what RecordBatch and ShardResult carry).
void append_frame(std::string& frames, std::string_view payload);
// Calls `each` for every payload; throws std::runtime_error on malformed frames.
void for_each_frame(std::string_view frames, const std::function<void(std::string_view)>& each);

std::string read_file_bytes(const std::filesystem::path& path);

// A record file of `header` holding the framed records.
void write_record_file(const std::filesystem::path& path, const formats::FileHeader& header, std::string_view frames);

}  // namespace explica::sharding
