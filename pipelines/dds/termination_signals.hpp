#pragma once
// SIGINT / SIGTERM while a stream runs: the handler only raises a flag, the transport's wait
// loops (which wake at least every kPollInterval) see it and throw DdsTransportError, and the
// unwinding deletes the participant — so peers see this process leave at once instead of
// after a lease expiry, and a record file being received is removed, not left half written.
//
// Every process ends within a bounded time after the signal, whatever the network does (issue
// 24, item 2).  The orderly way out can block where explica does not decide how long: Cyclone's
// participant deletion, a reliable write to a peer behind a cut link, a thread join.  So the
// first signal also starts a deadline (kShutdownDeadline, an alarm(2) armed inside the handler,
// which is async-signal-safe and needs no thread): when it passes, the SIGALRM handler writes
// "explica: SIGTERM: still running 5 s after the signal ...; exiting now with status 143" on
// stderr and _exit()s with the usual signal exit code, 128 + the signal's number (130 SIGINT,
// 143 SIGTERM).  A second SIGINT/SIGTERM ends the process the same way at once (the impatient
// Ctrl-C twice).  Once a signal has arrived the deadline stands even after the scope is gone:
// what hangs may be the cleanup after it (destructors, library teardown at exit).
// Decision: 5 s.  The orderly exit needs well under one: a worker announces that it leaves
// (waits at most 500 ms for the acknowledgement), deletes its participant (Cyclone lingers at
// most its WriterLingerDuration, 1 s, for unacknowledged data) and removes its scratch folder.
// It does not depend on the lease: nothing in the way out waits for a peer's lease to expire.
#include <atomic>
#include <chrono>

namespace explica::dds {

inline constexpr std::chrono::milliseconds kPollInterval{100};
inline constexpr std::chrono::seconds kShutdownDeadline{5};

// Installs the flag-raising handler for SIGINT and SIGTERM while it lives; restores the
// previous handlers on destruction (unless a signal arrived: then the process is on its way
// out and the deadline's handlers stay).  Commands create one; a library user may install its
// own.  `deadline` (whole seconds, at least 1) is the time from the first signal to _exit.
class TerminationSignalScope {
 public:
  explicit TerminationSignalScope(std::chrono::seconds deadline = kShutdownDeadline);
  ~TerminationSignalScope();
  TerminationSignalScope(const TerminationSignalScope&) = delete;
  TerminationSignalScope& operator=(const TerminationSignalScope&) = delete;
};

// The signal number received since the scope was installed, or 0.
int termination_signal();
// Throws DdsTransportError if a termination signal arrived.
void throw_if_terminated();
// The exit status of a process that ends because of `signal_number`: 128 + its number.
int signal_exit_status(int signal_number);

}  // namespace explica::dds
