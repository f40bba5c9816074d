#pragma once
// Reading a JSON file a user gives (a blocks dataset manifest, ...) with bounds: at most
// max_bytes (a device or a huge file never fills memory), nesting at most max_depth (checked by
// a scan before nlohmann builds the tree, whose destruction and dump recurse), and every failure
// an error naming the file: "FILE: is a folder", "FILE: cannot read: REASON", "FILE: not JSON:
// ...", "FILE: JSON nested deeper than N levels (at byte B)".
#include <cstddef>
#include <filesystem>
#include <stdexcept>

#include "formats/json_view.hpp"

namespace explica::formats {

class JsonFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kMaxJsonFileBytes = std::size_t{64} << 20;
inline constexpr std::size_t kMaxJsonFileDepth = 64;

Json read_json_file(const std::filesystem::path& path, std::size_t max_bytes = kMaxJsonFileBytes,
                    std::size_t max_depth = kMaxJsonFileDepth);

}  // namespace explica::formats
