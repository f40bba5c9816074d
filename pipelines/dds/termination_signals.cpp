#include "pipelines/dds/termination_signals.hpp"

#include <csignal>
#include <cstring>
#include <string>

#include "pipelines/dds/dds_error.hpp"

namespace explica::dds {
namespace {

volatile std::sig_atomic_t received_signal = 0;
struct sigaction previous_int {};
struct sigaction previous_term {};

extern "C" void on_termination_signal(int signal_number) { received_signal = signal_number; }

}  // namespace

TerminationSignalScope::TerminationSignalScope() {
  received_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_termination_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

TerminationSignalScope::~TerminationSignalScope() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

int termination_signal() { return received_signal; }

void throw_if_terminated() {
  if (const int signal_number = received_signal; signal_number != 0)
    throw DdsTransportError(std::string("interrupted by ") + (signal_number == SIGINT ? "SIGINT" : "SIGTERM") +
                            "; the DDS participant was deleted and the stream is incomplete");
}

}  // namespace explica::dds
