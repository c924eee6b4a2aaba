#pragma once
#include <stdexcept>
#include <string>

namespace tidepile {

/// Process exit codes shared by every executable.
/// interrupted: 128 + SIGINT, what a shell reports for a process a signal stopped.
enum class ExitCode : int { ok = 0, internal = 1, bad_input = 2, interrupted = 130 };

/// The one error type: a message the user must read and the exit code it maps to.
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  [[nodiscard]] ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

/// What the user must read about bad input: where (file), which key, what was found, what was expected.
struct InputProblem {
  std::string file;      ///< file the value came from ("command line" for --set)
  std::string key;       ///< parameter key or HDF5 path
  std::string found;     ///< the offending value, as text
  std::string expected;  ///< what would have been accepted
};

/// Bad input (parameters, artifacts, workflow files): exit code 2.
class InputError : public Error {
 public:
  explicit InputError(const InputProblem& problem);
  explicit InputError(const std::string& message) : Error(ExitCode::bad_input, message) {}
};

/// A numerical run that went wrong (instability, no convergence): exit code 2, since the
/// inputs (time step, stiffness) are what the user changes to mend it.
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& message) : Error(ExitCode::bad_input, message) {}
};

std::string format_problem(const InputProblem& problem);

}  // namespace tidepile
