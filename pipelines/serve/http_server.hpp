#pragma once
// The HTTP side of `explica serve` (cpp-httplib from Debian): the page's files and a small JSON
// API over a LabelingService.  Requests that write carry the annotator's token as
// "Authorization: Bearer TOKEN"; the annotator is whoever the token belongs to, never a field of
// the request, so nobody writes in another's name.
//
//   GET  /, /app.js, /style.css         the page (embedded in the binary)
//   GET  /api/health                    {"ok": true, "plans": n}
//   POST /api/join      {"annotator"}   {"annotator", "token"}
//   GET  /api/session                   where the annotator resumes, agreement so far
//   GET  /api/plans/K                   plan K (0-based) with the annotator's labels
//   GET  /api/plans/K/explanation       plan K explained (stages/explanation.hpp), once finished (else 409)
//   PUT  /api/labels    {"plan_id", "step", "current", "next"}
//   POST /api/finish    {"plan_id"}
//   GET  /api/summary                   every plan: labeled steps, finished, agreement
//   GET  /api/export                    the annotator's finished plans, JSON Lines
// A refused request answers {"error": "message"} with 400 (bad label or body: a field of the
// wrong JSON type, ill-formed UTF-8), 401 (token), 404, 409 (id taken, plan finished) or 500
// (the journal could not be written: nothing saved).  The routes themselves are
// api_requests.hpp's handle_api_request; this file only carries HTTP to it.
//
// Connections (issue 33: a slow client cannot starve the others): one thread per open
// connection, up to ServerLimits::max_connections (more connections than the 8 threads of
// cpp-httplib's fixed pool); at most max_connections_per_address at once from one client address
// (more are answered 503 and closed at once); a request must arrive whole within
// request_deadline, with no silence longer than read_timeout, so a client trickling a header one
// byte at a time holds its thread for request_deadline at most; stop() ends every connection
// within about 100 ms (a read in progress looks at the stop flag that often).
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "pipelines/serve/labeling_service.hpp"

namespace explica::pipelines::serve {

// Decided: a lab behind one NAT address with a dozen annotators, a browser opening up to six
// connections each, stays under 64 per address; 512 threads are a few MB of memory in use.
struct ServerLimits {
  std::size_t max_connections = 512;
  std::size_t max_connections_per_address = 64;
  std::chrono::milliseconds read_timeout{5000};       // longest silence inside a request
  std::chrono::milliseconds request_deadline{60000};  // a whole request, line to last body byte
  std::chrono::milliseconds keep_alive_timeout{5000}; // longest wait for the next request
  std::size_t keep_alive_max_requests = 100;
};

class GuardedServer;

class LabelServer {
 public:
  explicit LabelServer(ServerLimits limits = {});
  // The routes with the service at once (the tests' form).
  explicit LabelServer(LabelingService& service, ServerLimits limits = {});
  ~LabelServer();
  // Binds host:port (port 0: any free port) and returns the port; throws std::runtime_error
  // when the address cannot be bound.  `explica serve` binds before it creates any file.
  int bind(const std::string& host, int port);
  // The service requests go to; before run(), when the server was made without one.
  void serve(LabelingService& service);
  void run();   // serves until stop()
  void stop();  // from another thread or a signal-watching thread

 private:
  void add_routes();
  LabelingService* service_ = nullptr;
  std::unique_ptr<GuardedServer> server_;
};

}  // namespace explica::pipelines::serve
