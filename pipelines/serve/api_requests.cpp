// The JSON API's requests and replies (api_requests.hpp).
#include "pipelines/serve/api_requests.hpp"

#include "formats/json_fields.hpp"

namespace explica::pipelines::serve {
namespace {

using formats::Json;
using Fields = formats::JsonFields<Json>;

// Dumped so that a message quoting a client's bytes can always be sent.
std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

ApiReply error_reply(int status, const std::string& message) { return {status, dump(Json{{"error", message}})}; }

std::string bearer_token(const std::string& header) {
  const std::string prefix = "Bearer ";
  return header.rfind(prefix, 0) == 0 ? header.substr(prefix.size()) : std::string();
}

// A label is a few hundred bytes; its lists a few levels deep.
constexpr std::size_t kMaxBodyDepth = 16;

Json body_of(const ApiRequest& request) {
  try {
    Json j = formats::parse_ordered_json_text(request.body, "the request body: ", kMaxBodyDepth);
    if (!j.is_object()) throw ServiceError(400, "the request body must be a JSON object, found " + formats::json_found(j));
    return j;
  } catch (const formats::JsonFieldError& e) {
    throw ServiceError(400, e.what());
  }
}

// "/api/plans/K" (or "/api/plans/K" + suffix, e.g. "/explanation") with K 1 to 9 digits, as the
// route always was.
bool plan_index(const std::string& path, std::size_t& index, const std::string& suffix = "") {
  const std::string prefix = "/api/plans/";
  if (path.rfind(prefix, 0) != 0) return false;
  if (path.size() < prefix.size() + suffix.size() || path.compare(path.size() - suffix.size(), suffix.size(), suffix) != 0)
    return false;
  const std::string digits = path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return false;
  index = std::stoul(digits);
  return true;
}

ApiReply route(LabelingService& service, const ApiRequest& request) {
  const std::string& m = request.method;
  const std::string& path = request.path;
  auto who = [&] { return service.authenticate(bearer_token(request.authorization)); };
  if (m == "GET" && path == "/api/health") return {200, dump(Json{{"ok", true}, {"plans", service.plan_count()}})};
  if (m == "POST" && path == "/api/join") {
    const Json body = body_of(request);
    return {200, dump(service.join(Fields(body, "").string("annotator")))};
  }
  if (m == "GET" && path == "/api/session") return {200, dump(service.session(who()))};
  std::size_t index = 0;
  if (m == "GET" && plan_index(path, index)) {
    const std::string annotator = who();
    return {200, service.plan(annotator, index)};
  }
  if (m == "GET" && plan_index(path, index, "/explanation")) {
    const std::string annotator = who();
    return {200, service.explanation(annotator, index)};
  }
  if (m == "PUT" && path == "/api/labels") {
    const std::string annotator = who();
    const Json body = body_of(request);
    const Fields f(body, "");
    const std::string plan_id = f.string("plan_id");
    const std::uint64_t step = f.unsigned_integer("step");
    const auto current = f.strings("current");
    const auto next = f.strings("next");
    return {200, dump(service.label(annotator, plan_id, static_cast<std::size_t>(step), current, next))};
  }
  if (m == "POST" && path == "/api/finish") {
    const std::string annotator = who();
    const Json body = body_of(request);
    return {200, dump(service.finish(annotator, Fields(body, "").string("plan_id")))};
  }
  if (m == "GET" && path == "/api/summary") return {200, dump(service.summary(who()))};
  if (m == "GET" && path == "/api/export") return {200, service.export_labels(who()), "application/x-ndjson"};
  return error_reply(404, "no such request: " + m + " " + path);
}

}  // namespace

ApiReply handle_api_request(LabelingService& service, const ApiRequest& request) {
  try {
    return route(service, request);
  } catch (const ServiceError& e) {
    return error_reply(e.status(), e.what());
  } catch (const formats::JsonFieldError& e) {
    return error_reply(400, e.what());
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    return error_reply(500, std::string("not saved: ") + e.what());
  }
}

}  // namespace explica::pipelines::serve
