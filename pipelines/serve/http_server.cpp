// Routes of `explica serve` (http_server.hpp).
#include "pipelines/serve/http_server.hpp"

#include <httplib.h>

#include "pipelines/serve/api_requests.hpp"
#include "pipelines/serve/http_connections.hpp"
#include "pipelines/serve/page_assets.hpp"

namespace explica::pipelines::serve {
namespace {

using formats::Json;

constexpr const char* kJson = "application/json; charset=utf-8";

void send_error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(Json{{"error", message}}.dump(-1, ' ', false, Json::error_handler_t::replace), kJson);
}

}  // namespace

LabelServer::LabelServer(ServerLimits limits) : server_(std::make_unique<GuardedServer>(limits)) { add_routes(); }

LabelServer::LabelServer(LabelingService& service, ServerLimits limits) : LabelServer(limits) { serve(service); }

void LabelServer::serve(LabelingService& service) { service_ = &service; }

void LabelServer::add_routes() {
  auto& s = *server_;
  const ServerLimits& limits = server_->limits();
  s.set_payload_max_length(1 << 20);  // a label is a few hundred bytes
  s.set_keep_alive_max_count(limits.keep_alive_max_requests);
  s.set_keep_alive_timeout(std::chrono::duration_cast<std::chrono::seconds>(limits.keep_alive_timeout).count());
  s.set_read_timeout(limits.read_timeout);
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
  // Every /api/ request goes to the service's request handler (api_requests.hpp), which also
  // answers 404 for a route it does not know.
  auto api = [this](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    if (!service_) return send_error(res, 503, "starting");
    const ApiReply reply =
        handle_api_request(*service_, {req.method, req.path, req.get_header_value("Authorization"), req.body});
    res.status = reply.status;
    res.set_content(reply.body, reply.content_type.c_str());
  };
  s.Get(R"(/api/.*)", api);
  s.Post(R"(/api/.*)", api);
  s.Put(R"(/api/.*)", api);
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
void LabelServer::stop() {
  server_->stop_connections();
  server_->stop();
}

}  // namespace explica::pipelines::serve
