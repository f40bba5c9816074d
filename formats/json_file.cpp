#include "formats/json_file.hpp"

#include <string>

#include "formats/json_fields.hpp"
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
  try {  // nesting, ill-formed UTF-8 (named by its field) and syntax, as every JSON reader checks them
    return parse_ordered_json_text(text, name + ": ", max_depth);
  } catch (const JsonFieldError& e) {
    throw JsonFileError(e.what());
  }
}

}  // namespace explica::formats
