// The termination flag and the shutdown deadline (termination_signals.hpp).
#include "pipelines/dds/termination_signals.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "pipelines/dds/dds_error.hpp"

namespace explica::dds {
namespace {

volatile std::sig_atomic_t received_signal = 0;
volatile std::sig_atomic_t deadline_seconds = 5;
struct sigaction previous_int {};
struct sigaction previous_term {};
struct sigaction previous_alarm {};

// The handlers may only call async-signal-safe functions: no allocation, no stdio.  The
// messages are made here, by hand, from the signal's number and the deadline.
void append(char* out, std::size_t& at, std::size_t size, const char* text) {
  while (*text && at + 1 < size) out[at++] = *text++;
}

void append_number(char* out, std::size_t& at, std::size_t size, long value) {
  char digits[24];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value > 0 && n < 23);
  while (n > 0 && at + 1 < size) out[at++] = digits[--n];
}

const char* name_of(int signal_number) {
  return signal_number == SIGINT ? "SIGINT" : signal_number == SIGTERM ? "SIGTERM" : "a signal";
}

[[noreturn]] void leave_now(int signal_number, const char* why) {
  char message[256];
  std::size_t at = 0;
  append(message, at, sizeof message, "explica: ");
  append(message, at, sizeof message, name_of(signal_number));
  append(message, at, sizeof message, why);
  append(message, at, sizeof message, "; exiting now with status ");
  append_number(message, at, sizeof message, signal_exit_status(signal_number));
  append(message, at, sizeof message, "\n");
  [[maybe_unused]] const ssize_t written = ::write(STDERR_FILENO, message, at);
  ::_exit(signal_exit_status(signal_number));
}

extern "C" void on_deadline(int) {
  const int signal_number = received_signal;
  char why[96];
  std::size_t at = 0;
  append(why, at, sizeof why, ": still running ");
  append_number(why, at, sizeof why, deadline_seconds);
  append(why, at, sizeof why, " s after the signal (blocked on a peer that no longer answers?)");
  why[at] = '\0';
  leave_now(signal_number, why);
}

extern "C" void on_termination_signal(int signal_number) {
  if (received_signal != 0) leave_now(received_signal, ": a second termination signal");
  received_signal = signal_number;
  ::alarm(static_cast<unsigned>(deadline_seconds));
}

}  // namespace

int signal_exit_status(int signal_number) { return 128 + signal_number; }

TerminationSignalScope::TerminationSignalScope(std::chrono::seconds deadline) {
  received_signal = 0;
  deadline_seconds = static_cast<std::sig_atomic_t>(deadline.count() < 1 ? 1 : deadline.count());
  struct sigaction alarm_action {};
  alarm_action.sa_handler = on_deadline;
  sigemptyset(&alarm_action.sa_mask);
  sigaction(SIGALRM, &alarm_action, &previous_alarm);
  struct sigaction action {};
  action.sa_handler = on_termination_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

TerminationSignalScope::~TerminationSignalScope() {
  if (received_signal != 0) return;  // on the way out: the deadline (and its handlers) stand
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
  sigaction(SIGALRM, &previous_alarm, nullptr);
}

int termination_signal() { return received_signal; }

void throw_if_terminated() {
  if (const int signal_number = received_signal; signal_number != 0)
    throw DdsTransportError(std::string("interrupted by ") + (signal_number == SIGINT ? "SIGINT" : "SIGTERM") +
                            "; the DDS participant was deleted and the stream is incomplete");
}

}  // namespace explica::dds
