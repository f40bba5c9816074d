#pragma once
// The hash of a file's every byte (XXH3-128, formats/content_hash.hpp): the name of its object
// in the content-addressed cache and what the stat cache remembers.  A record file's own
// content hash covers its records only; this one also sees a flipped byte in a header, a frame
// or the end marker.
#include <cstdint>
#include <filesystem>
#include <string>

namespace explica::pipelines::versioning {

// Empty when the file does not exist; throws formats::TextFileError ("FILE: is a FIFO (named
// pipe), not a regular file", "FILE: cannot read: ...") or std::system_error when it cannot be read.
std::string file_hash(const std::filesystem::path& path, std::uintmax_t* bytes = nullptr);

}  // namespace explica::pipelines::versioning
