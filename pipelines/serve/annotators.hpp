#pragma once
// Annotators and their tokens: who may write which labels.
//
// An annotator joins under an id they choose (letters, digits, '-', '_', '.', at most 64) and
// receives a random 128-bit token (from /dev/urandom, 32 hex digits); every later request names
// the annotator only through that token, so one annotator cannot write another's labels.  An id
// already taken is refused: its owner resumes with the token the page keeps (localStorage).
// The journal stores a digest of each token, never the token, so the journal file does not
// grant write access to whoever reads it.  Tokens guard against mistakes and curious
// colleagues on a lab network, not against an attacker on the path: the server speaks plain
// HTTP and binds to 127.0.0.1 unless told otherwise.
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace explica::pipelines::serve {

// Empty when `id` is an acceptable annotator id, else why not.
std::string annotator_id_problem(const std::string& id);
std::string new_token();                              // 32 lowercase hex digits
std::string token_digest(const std::string& token);  // what the journal keeps

class AnnotatorRegistry {
 public:
  bool has(const std::string& id) const { return digests_.count(id) != 0; }
  void add(const std::string& id, const std::string& digest);  // throws std::invalid_argument when taken
  // The annotator whose token this is, if any.
  std::optional<std::string> who(const std::string& token) const;
  std::vector<std::string> ids() const;  // in order of joining
  std::size_t size() const { return order_.size(); }

 private:
  std::map<std::string, std::string> digests_;  // id -> token digest
  std::map<std::string, std::string> owners_;   // token digest -> id
  std::vector<std::string> order_;
};

}  // namespace explica::pipelines::serve
