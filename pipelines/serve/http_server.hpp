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
#include <memory>
#include <string>

#include "pipelines/serve/labeling_service.hpp"

namespace httplib {
class Server;
}

namespace explica::pipelines::serve {

class LabelServer {
 public:
  explicit LabelServer(LabelingService& service);
  ~LabelServer();
  // Binds host:port (port 0: any free port) and returns the port; throws std::runtime_error
  // when the address cannot be bound.
  int bind(const std::string& host, int port);
  void run();   // serves until stop()
  void stop();  // from another thread or a signal-watching thread

 private:
  LabelingService& service_;
  std::unique_ptr<httplib::Server> server_;
};

}  // namespace explica::pipelines::serve
