#pragma once
// The JSON API of `explica serve` without the socket: one request (method, path, the
// Authorization header, the body) in, one reply (status, body) out.  http_server.cpp hands every
// /api/ request to handle_api_request, so the rules for request bodies are tested (and fuzzed,
// tests/fuzz/serve_request_fuzz.cpp) without HTTP.  Routes and replies: http_server.hpp.
//
// Request bodies are read with formats/json_fields.hpp's exact types: "step" only a JSON
// integer >= 0 (1.5 and 2.0 are refused, never truncated), "annotator" and "plan_id" only
// strings, "current" and "next" only lists of strings, and the body only well-formed UTF-8.
// Every such refusal is 400 naming the field and what was found; 500 is kept for what the
// server itself failed to do (the journal could not be written: nothing saved).  Every reply
// body is JSON that can be sent (an error message quoting a client's bytes is dumped with
// U+FFFD for any ill-formed byte).
#include <string>

#include "pipelines/serve/labeling_service.hpp"

namespace explica::pipelines::serve {

struct ApiRequest {
  std::string method;         // GET, POST, PUT
  std::string path;           // "/api/labels"
  std::string authorization;  // the Authorization header ("Bearer TOKEN"), may be empty
  std::string body;
};

struct ApiReply {
  int status = 200;
  std::string body;
  std::string content_type = "application/json; charset=utf-8";
};

ApiReply handle_api_request(LabelingService& service, const ApiRequest& request);

}  // namespace explica::pipelines::serve
