// Routes of `explica serve` (http_server.hpp).
#include "pipelines/serve/http_server.hpp"

#include <httplib.h>

#include "pipelines/serve/page_assets.hpp"

namespace explica::pipelines::serve {
namespace {

using formats::Json;

constexpr const char* kJson = "application/json; charset=utf-8";

void send_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(Json{{"error", message}}.dump(), kJson);
}

std::string bearer_token(const httplib::Request& req) {
  const std::string header = req.get_header_value("Authorization");
  const std::string prefix = "Bearer ";
  return header.rfind(prefix, 0) == 0 ? header.substr(prefix.size()) : std::string();
}

Json body_of(const httplib::Request& req) {
  try {
    Json j = Json::parse(req.body);
    if (!j.is_object()) throw ServiceError(400, "the request body must be a JSON object");
    return j;
  } catch (const Json::exception& e) {
    throw ServiceError(400, std::string("the request body is not JSON: ") + e.what());
  }
}

template <class T>
T field(const Json& body, const char* key) {
  const auto it = body.find(key);
  if (it == body.end()) throw ServiceError(400, std::string("missing field '") + key + "'");
  try {
    return it->get<T>();
  } catch (const Json::exception&) {
    throw ServiceError(400, std::string("field '") + key + "' has the wrong type (" + it->type_name() + ")");
  }
}

// Runs `handler`, turning refusals into their status and anything else into 500.
template <class Handler>
auto guarded(Handler handler) {
  return [handler](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    try {
      handler(req, res);
    } catch (const ServiceError& e) {
      send_error(res, e.status(), e.what());
    } catch (const std::exception& e) {
      send_error(res, 500, std::string("not saved: ") + e.what());
    }
  };
}

}  // namespace

LabelServer::LabelServer(LabelingService& service) : service_(service), server_(std::make_unique<httplib::Server>()) {
  auto& s = *server_;
  LabelingService* svc = &service_;
  s.set_payload_max_length(1 << 20);  // a label is a few hundred bytes
  auto page = [](const httplib::Request& req, httplib::Response& res) {
    const PageAsset* asset = page_asset(req.path);
    if (!asset) return send_error(res, 404, "no such page: " + req.path);
    res.set_header("Content-Security-Policy", "default-src 'self'; img-src 'self' data:; style-src 'self'");
    res.set_content(std::string(asset->content), std::string(asset->content_type).c_str());
  };
  s.Get("/", page);
  s.Get("/index.html", page);
  s.Get("/app.js", page);
  s.Get("/style.css", page);
  s.Get("/api/health", guarded([svc](const httplib::Request&, httplib::Response& res) {
          res.set_content(Json{{"ok", true}, {"plans", svc->plan_count()}}.dump(), kJson);
        }));
  s.Post("/api/join", guarded([svc](const httplib::Request& req, httplib::Response& res) {
           res.set_content(svc->join(field<std::string>(body_of(req), "annotator")).dump(), kJson);
         }));
  s.Get("/api/session", guarded([svc](const httplib::Request& req, httplib::Response& res) {
          res.set_content(svc->session(svc->authenticate(bearer_token(req))).dump(), kJson);
        }));
  s.Get(R"(/api/plans/(\d{1,9}))", guarded([svc](const httplib::Request& req, httplib::Response& res) {
          const std::string who = svc->authenticate(bearer_token(req));
          res.set_content(svc->plan(who, std::stoul(req.matches[1].str())), kJson);
        }));
  s.Get(R"(/api/plans/(\d{1,9})/explanation)", guarded([svc](const httplib::Request& req, httplib::Response& res) {
          const std::string who = svc->authenticate(bearer_token(req));
          res.set_content(svc->explanation(who, std::stoul(req.matches[1].str())), kJson);
        }));
  s.Put("/api/labels", guarded([svc](const httplib::Request& req, httplib::Response& res) {
          const std::string who = svc->authenticate(bearer_token(req));
          const Json body = body_of(req);
          const Json reply = svc->label(who, field<std::string>(body, "plan_id"), field<std::size_t>(body, "step"),
                                        field<std::vector<std::string>>(body, "current"),
                                        field<std::vector<std::string>>(body, "next"));
          res.set_content(reply.dump(), kJson);
        }));
  s.Post("/api/finish", guarded([svc](const httplib::Request& req, httplib::Response& res) {
           const std::string who = svc->authenticate(bearer_token(req));
           res.set_content(svc->finish(who, field<std::string>(body_of(req), "plan_id")).dump(), kJson);
         }));
  s.Get("/api/summary", guarded([svc](const httplib::Request& req, httplib::Response& res) {
          res.set_content(svc->summary(svc->authenticate(bearer_token(req))).dump(), kJson);
        }));
  s.Get("/api/export", guarded([svc](const httplib::Request& req, httplib::Response& res) {
          res.set_content(svc->export_labels(svc->authenticate(bearer_token(req))), "application/x-ndjson");
        }));
}

LabelServer::~LabelServer() = default;

int LabelServer::bind(const std::string& host, int port) {
  if (port == 0) {
    const int bound = server_->bind_to_any_port(host);
    if (bound <= 0) throw std::runtime_error("cannot listen on " + host + " (any port)");
    return bound;
  }
  if (!server_->bind_to_port(host, port))
    throw std::runtime_error("cannot listen on " + host + ":" + std::to_string(port) +
                             " (in use, or not an address of this machine)");
  return port;
}

void LabelServer::run() { server_->listen_after_bind(); }
void LabelServer::stop() { server_->stop(); }

}  // namespace explica::pipelines::serve
