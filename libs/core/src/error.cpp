#include "tidepile/core/error.hpp"

namespace tidepile {

std::string format_problem(const InputProblem& p) {
  std::string msg = p.file.empty() ? std::string() : p.file + ": ";
  if (!p.key.empty()) msg += "'" + p.key + "': ";
  if (!p.found.empty()) msg += "found " + p.found + ", ";
  msg += "expected " + p.expected;
  return msg;
}

InputError::InputError(const InputProblem& problem) : Error(ExitCode::bad_input, format_problem(problem)) {}

}  // namespace tidepile
