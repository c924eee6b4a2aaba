#include "tidepile/workflow/executor.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <cerrno>

#include "tidepile/core/error.hpp"
#include "tidepile/core/process.hpp"

namespace tidepile::workflow {

void LocalExecutor::start(const Job& job) {
  const int pid = spawn_process(job.argv, job.stdout_file, job.stderr_file);
  children_[pid] = {job.instance, std::chrono::steady_clock::now()};
}

Completion LocalExecutor::wait_any() {
  int status = 0;
  pid_t pid = -1;
  do {
    pid = ::waitpid(-1, &status, 0);
  } while (pid > 0 && !children_.count(pid));
  if (pid < 0 && errno == EINTR) return {Completion::none};
  if (pid < 0) throw Error(ExitCode::internal, "waitpid failed with jobs still running");
  const Child child = children_.at(pid);
  children_.erase(pid);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - child.started).count();
  return {child.instance, exit_code_of(status), wall};
}

void LocalExecutor::terminate_all() {
  for (const auto& [pid, child] : children_) ::kill(pid, SIGTERM);
  for (const auto& [pid, child] : children_) ::waitpid(pid, nullptr, 0);
  children_.clear();
}

}  // namespace tidepile::workflow
