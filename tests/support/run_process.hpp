#pragma once
// Test helper: runs a command through the shell and returns its exit code and combined output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace tidepile::testing {

struct ProcessResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

inline ProcessResult run_process(const std::string& command) {
  ProcessResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// Runs `command` and expects it refused as bad input: exit code 2 and `message` in its output.
inline void expect_refused(const std::string& command, const std::string& message) {
  const ProcessResult r = run_process(command);
  EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.output;
  EXPECT_NE(r.output.find(message), std::string::npos) << command << "\n" << r.output;
}

inline std::string bin(const std::string& executable) { return std::string(TIDEPILE_BIN_DIR) + "/" + executable; }

/// Shell command that seals `files` again after an h5py edit (scripts/artifact_seal.py): the test
/// then models a writer that wrote wrong content, which the readers' own checks must catch,
/// rather than damage on disk, which the seal catches first.
inline std::string reseal(const std::string& files) {
  return "/usr/bin/python3 " + std::string(TIDEPILE_SOURCE_DIR) + "/scripts/artifact_seal.py reseal " + files;
}

}  // namespace tidepile::testing
