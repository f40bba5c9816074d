// Annotator ids and tokens (annotators.hpp).
#include "pipelines/serve/annotators.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "formats/content_hash.hpp"

namespace explica::pipelines::serve {

std::string annotator_id_problem(const std::string& id) {
  if (id.empty()) return "the annotator id is empty";
  if (id.size() > 64) return "the annotator id is longer than 64 characters";
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                    c == '_' || c == '.';
    if (!ok) return "the annotator id '" + id + "' may hold only letters, digits, '-', '_' and '.'";
  }
  return {};
}

std::string new_token() {
  unsigned char bytes[16];
  std::ifstream random("/dev/urandom", std::ios::binary);
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes))
    throw std::runtime_error("cannot read /dev/urandom for a token");
  std::string hex;
  char digits[3];
  for (unsigned char b : bytes) {
    std::snprintf(digits, sizeof digits, "%02x", b);
    hex += digits;
  }
  return hex;
}

std::string token_digest(const std::string& token) { return formats::content_hash_hex("explica-serve-token:" + token); }

void AnnotatorRegistry::add(const std::string& id, const std::string& digest) {
  if (has(id)) throw std::invalid_argument("annotator '" + id + "' already joined");
  digests_[id] = digest;
  owners_[digest] = id;
  order_.push_back(id);
}

std::optional<std::string> AnnotatorRegistry::who(const std::string& token) const {
  if (token.empty()) return std::nullopt;
  const auto it = owners_.find(token_digest(token));
  if (it == owners_.end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> AnnotatorRegistry::ids() const { return order_; }

}  // namespace explica::pipelines::serve
