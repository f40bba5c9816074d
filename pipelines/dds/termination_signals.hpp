#pragma once
// SIGINT / SIGTERM while a stream runs: the handler only raises a flag, the transport's wait
// loops (which wake at least every kPollInterval) see it and throw DdsTransportError, and the
// unwinding deletes the participant — so peers see this process leave at once instead of
// after a lease expiry, and a record file being received is removed, not left half written.
#include <atomic>
#include <chrono>

namespace explica::dds {

inline constexpr std::chrono::milliseconds kPollInterval{100};

// Installs the flag-raising handler for SIGINT and SIGTERM while it lives; restores the
// previous handlers on destruction.  Commands create one; a library user may install its own.
class TerminationSignalScope {
 public:
  TerminationSignalScope();
  ~TerminationSignalScope();
  TerminationSignalScope(const TerminationSignalScope&) = delete;
  TerminationSignalScope& operator=(const TerminationSignalScope&) = delete;
};

// The signal number received since the scope was installed, or 0.
int termination_signal();
// Throws DdsTransportError if a termination signal arrived.
void throw_if_terminated();

}  // namespace explica::dds
