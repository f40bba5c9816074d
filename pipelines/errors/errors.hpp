#pragma once
// The error vocabulary of the pipelines layer, at the bottom of its house: the exit codes every
// `explica` command returns and the one exception for bad usage or bad input.  Every room of
// pipelines/ (catalog, runner, versioning, reports, endpoints, ..., and commands on top) includes
// this header; none of them reaches up to commands/ for it.
//
// Exit codes, the same for every subcommand:
//   0  success
//   1  a negative answer: invalid plan, unsolvable task, a verify that found a problem, ...
//   2  bad usage or bad input (unreadable file, corrupt records, PDDL error)
#include <stdexcept>

namespace explica::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitNegative = 1;
inline constexpr int kExitBadInput = 2;

// Thrown for bad usage or bad input; main prints it and exits 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace explica::cli
