#pragma once
// How `explica serve` holds its connections (http_server.hpp says the rules, ServerLimits the
// numbers): cpp-httplib parses requests and writes responses; this file decides which
// connections it works on and for how long.
//
// cpp-httplib 0.11 (Debian 12) offers set_read_timeout (per read: a client sending one byte a
// second never trips it), set_keep_alive_max_count / set_keep_alive_timeout and new_task_queue
// (its default, a fixed pool of 8 threads, is what 16 half-open requests starved).  It has no
// per-address limit and no deadline for a whole request, so GuardedServer overrides the one
// virtual cpp-httplib calls for each accepted socket, process_and_close_socket: it counts the
// client's address (over the cap: 503 and close), then runs the keep-alive loop itself over a
// socket stream whose reads end at the request's deadline or when the server stops, and hands
// each request to cpp-httplib's own process_request.  ConnectionThreads gives every connection
// a thread of its own, up to max_connections (beyond: they wait their turn).
#include <httplib.h>

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "pipelines/serve/http_server.hpp"

namespace explica::pipelines::serve {

// A thread per connection, up to `max_threads`; threads are made when none is idle and kept.
class ConnectionThreads : public httplib::TaskQueue {
 public:
  explicit ConnectionThreads(std::size_t max_threads) : max_threads_(max_threads) {}
  ~ConnectionThreads() override;
  void enqueue(std::function<void()> job) override;
  void shutdown() override;

 private:
  void work();
  const std::size_t max_threads_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> threads_;
  std::size_t idle_ = 0;
  bool shutting_down_ = false;
};

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ServerLimits limits);
  // Makes every connection's reads end within ~100 ms (then cpp-httplib's stop).
  void stop_connections() { stopping_ = true; }
  const ServerLimits& limits() const { return limits_; }

 private:
  bool process_and_close_socket(socket_t sock) override;
  // The address's slot; false when it already holds max_connections_per_address.
  bool take_slot(const std::string& address);
  void release_slot(const std::string& address);

  const ServerLimits limits_;
  std::atomic<bool> stopping_{false};
  std::mutex slots_mutex_;
  std::map<std::string, std::size_t> open_by_address_;
};

}  // namespace explica::pipelines::serve
