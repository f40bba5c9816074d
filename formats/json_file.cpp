#include "formats/json_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "formats/bounded_text.hpp"

namespace explica::formats {

Json read_json_file(const std::filesystem::path& path, std::size_t max_bytes, std::size_t max_depth) {
  const std::string name = path.string();
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw JsonFileError(name + ": is a folder, expected a JSON file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw JsonFileError(name + ": cannot read: " + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw JsonFileError(name + ": larger than " + std::to_string(max_bytes >> 20) + " MiB, not read");
  }
  if (in.bad()) throw JsonFileError(name + ": cannot read: " + std::strerror(errno));
  const std::size_t deep = json_nesting_exceeds(text, max_depth);
  if (deep != std::string::npos)
    throw JsonFileError(name + ": JSON nested deeper than " + std::to_string(max_depth) + " levels (at byte " +
                        std::to_string(deep) + ")");
  try {
    return Json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw JsonFileError(name + ": not JSON: " + e.what());
  }
}

}  // namespace explica::formats
