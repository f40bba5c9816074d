#include "formats/json_file.hpp"

#include <string>

#include "formats/bounded_text.hpp"
#include "formats/text_file.hpp"

namespace explica::formats {

Json read_json_file(const std::filesystem::path& path, std::size_t max_bytes, std::size_t max_depth) {
  const std::string name = path.string();
  std::string text;
  try {
    text = read_text_file(name, "JSON file", max_bytes);
  } catch (const TextFileError& e) {
    throw JsonFileError(e.what());
  }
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
