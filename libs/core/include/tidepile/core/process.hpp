#pragma once
// Child processes: the runner's stage jobs and the report's drawing script.
#include <filesystem>
#include <string>
#include <vector>

namespace tidepile {

/// Starts argv[0] (looked up on PATH) with stdin from /dev/null and stdout/stderr to the files
/// (stderr appended to, so that a resumed stage's log keeps its earlier segments); returns its pid. The child gets
/// SIGTERM when this process dies (PR_SET_PDEATHSIG), so a killed parent leaves no orphan burning CPU.
int spawn_process(const std::vector<std::string>& argv, const std::filesystem::path& stdout_file,
                  const std::filesystem::path& stderr_file);

/// Exit code of a waitpid status; -1 when the child was killed by a signal.
int exit_code_of(int wait_status);

/// Runs a command to completion and returns its exit code, stdout and stderr.
struct Captured {
  int exit_code = -1;
  std::string out;
  std::string err;
};
Captured run_and_capture(const std::vector<std::string>& argv);

}  // namespace tidepile
