#include "formats/schema.hpp"

#include "formats/content_hash.hpp"

namespace explica::formats {

std::string schema_text_for(std::string_view type_name, std::uint32_t version,
                            const std::vector<std::string>& struct_definitions) {
  std::string text = "// explica record schema " + std::string(type_name) + " version " +
                     std::to_string(version) + "\nmodule explica {\n";
  for (const auto& definition : struct_definitions) text += definition;
  text += "};\n";
  return text;
}

std::uint64_t schema_hash_of(std::string_view schema_text) { return hash64(schema_text); }

}  // namespace explica::formats
