#pragma once
// Content hashes identify data: a record file's records, a stage run's inputs, a model.
// XXH3-128 from libxxhash: fast enough to hash every byte a stage reads, collision-safe for
// versioning datasets (not a defence against an adversary).
#include <cstdint>
#include <string>
#include <string_view>

namespace explica::formats {

class ContentHasher {
 public:
  ContentHasher();
  ~ContentHasher();
  ContentHasher(const ContentHasher&) = delete;
  ContentHasher& operator=(const ContentHasher&) = delete;

  void update(const void* data, std::size_t size);
  void update(std::string_view bytes) { update(bytes.data(), bytes.size()); }
  std::string hex_digest() const;  // 32 lowercase hex digits

 private:
  void* state_;
};

std::string content_hash_hex(std::string_view bytes);
std::uint64_t hash64(std::string_view bytes);

}  // namespace explica::formats
