// The connections of `explica serve` (http_connections.hpp).
#include "pipelines/serve/http_connections.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace explica::pipelines::serve {
namespace {

using Clock = std::chrono::steady_clock;

// How often a wait looks at the stop flag.
constexpr std::chrono::milliseconds kStopSlice{100};
constexpr std::chrono::milliseconds kWriteTimeout{5000};

void address_of(const sockaddr_storage& a, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
    port = ntohs(v6->sin6_port);
  }
  ip = text;
}

// A connected socket as cpp-httplib's Stream, buffered like its own SocketStream (its line
// reader takes one byte a call), with every wait cut at the request's deadline and at stop.
class DeadlineStream : public httplib::Stream {
 public:
  DeadlineStream(int fd, const ServerLimits& limits, const std::atomic<bool>& stopping)
      : fd_(fd), limits_(limits), stopping_(stopping) {}

  // Waits up to `timeout` for the first byte of a next request (already buffered counts).
  bool wait_for_request(std::chrono::milliseconds timeout) {
    deadline_ = Clock::time_point::max();
    return begin_ < end_ || wait(POLLIN, timeout, false);
  }
  void begin_request() { deadline_ = Clock::now() + limits_.request_deadline; }

  bool is_readable() const override { return begin_ < end_ || wait(POLLIN, limits_.read_timeout, true); }
  bool is_writable() const override { return wait(POLLOUT, kWriteTimeout, false); }

  ssize_t read(char* ptr, size_t size) override {
    if (begin_ == end_) {
      if (!wait(POLLIN, limits_.read_timeout, true)) return -1;
      ssize_t n;
      do n = ::recv(fd_, buffer_, sizeof buffer_, 0);
      while (n < 0 && errno == EINTR);
      if (n <= 0) return n;
      begin_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    const std::size_t k = std::min(size, end_ - begin_);
    std::memcpy(ptr, buffer_ + begin_, k);
    begin_ += k;
    return static_cast<ssize_t>(k);
  }

  ssize_t write(const char* ptr, size_t size) override {
    std::size_t written = 0;
    while (written < size) {
      if (!wait(POLLOUT, kWriteTimeout, false)) return -1;
      const ssize_t n = ::send(fd_, ptr + written, size - written, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) return -1;
      written += static_cast<std::size_t>(n);
    }
    return static_cast<ssize_t>(size);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t length = sizeof a;
    if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&a), &length) == 0) address_of(a, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t length = sizeof a;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &length) == 0) address_of(a, ip, port);
  }
  socket_t socket() const override { return fd_; }

 private:
  // Up to `timeout` (and, for a request's reads, not past its deadline) for `events`, looking
  // at the stop flag every kStopSlice; false on timeout, stop or error.
  bool wait(short events, std::chrono::milliseconds timeout, bool within_request) const {
    const auto until = std::min(Clock::now() + timeout, within_request ? deadline_ : Clock::time_point::max());
    for (;;) {
      if (stopping_) return false;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      if (left.count() <= 0) return false;
      pollfd p{fd_, events, 0};
      const int rc = ::poll(&p, 1, static_cast<int>(std::min(left, kStopSlice).count()));
      if (rc < 0 && errno == EINTR) continue;
      if (rc < 0) return false;
      if (rc > 0) return (p.revents & (events | POLLHUP | POLLERR)) != 0;
    }
  }

  int fd_;
  const ServerLimits& limits_;
  const std::atomic<bool>& stopping_;
  Clock::time_point deadline_ = Clock::time_point::max();
  char buffer_[4096];
  std::size_t begin_ = 0, end_ = 0;
};

}  // namespace

ConnectionThreads::~ConnectionThreads() { shutdown(); }

void ConnectionThreads::enqueue(std::function<void()> job) {
  std::lock_guard<std::mutex> lock(mutex_);
  jobs_.push_back(std::move(job));
  // Every waiting job gets an idle thread or a new one, while the cap allows.
  if (jobs_.size() > idle_ && threads_.size() < max_threads_) threads_.emplace_back([this] { work(); });
  wake_.notify_one();
}

void ConnectionThreads::shutdown() {
  std::vector<std::thread> threads;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    shutting_down_ = true;
    threads.swap(threads_);
  }
  wake_.notify_all();
  for (auto& t : threads) t.join();
}

void ConnectionThreads::work() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ++idle_;
      wake_.wait(lock, [this] { return shutting_down_ || !jobs_.empty(); });
      --idle_;
      if (jobs_.empty()) return;  // shutting down with nothing left (queued sockets are still closed)
      job = std::move(jobs_.front());
      jobs_.pop_front();
    }
    job();
  }
}

GuardedServer::GuardedServer(ServerLimits limits) : limits_(limits) {
  new_task_queue = [this] { return new ConnectionThreads(limits_.max_connections); };
}

bool GuardedServer::take_slot(const std::string& address) {
  std::lock_guard<std::mutex> lock(slots_mutex_);
  std::size_t& open = open_by_address_[address];
  if (open >= limits_.max_connections_per_address) return false;
  ++open;
  return true;
}

void GuardedServer::release_slot(const std::string& address) {
  std::lock_guard<std::mutex> lock(slots_mutex_);
  const auto it = open_by_address_.find(address);
  if (it != open_by_address_.end() && --it->second == 0) open_by_address_.erase(it);
}

bool GuardedServer::process_and_close_socket(socket_t sock) {
  DeadlineStream stream(sock, limits_, stopping_);
  std::string address;
  int port = 0;
  stream.get_remote_ip_and_port(address, port);
  bool ok = false;
  if (!take_slot(address)) {
    const std::string body = "{\"error\": \"too many connections from " + address + "\"}";
    const std::string busy = "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json; charset=utf-8\r\n"
                             "Content-Length: " + std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body;
    stream.write(busy.data(), busy.size());
  } else {
    for (std::size_t left = limits_.keep_alive_max_requests; left > 0 && !stopping_; --left) {
      const bool first = left == limits_.keep_alive_max_requests;
      if (!stream.wait_for_request(first ? limits_.read_timeout : limits_.keep_alive_timeout)) break;
      stream.begin_request();
      bool closed = false;
      ok = process_request(stream, left == 1, closed, nullptr);
      if (!ok || closed) break;
    }
    release_slot(address);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace explica::pipelines::serve
