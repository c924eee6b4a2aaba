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
  const Completion c = completion(children_.at(pid), status);
  children_.erase(pid);
  return c;
}

Completion LocalExecutor::completion(const Child& child, int status) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - child.started).count();
  return {child.instance, exit_code_of(status), wall};
}

std::vector<Completion> LocalExecutor::terminate_all() {
  std::vector<Completion> ended;
  int status = 0;
  for (auto it = children_.begin(); it != children_.end();) {  // those that ended on their own first
    if (::waitpid(it->first, &status, WNOHANG) == it->first) {
      ended.push_back(completion(it->second, status));
      it = children_.erase(it);
    } else {
      ++it;
    }
  }
  for (const auto& [pid, child] : children_) ::kill(pid, SIGTERM);
  for (const auto& [pid, child] : children_) {
    if (::waitpid(pid, &status, 0) == pid) ended.push_back(completion(child, status));
  }
  children_.clear();
  return ended;
}

}  // namespace tidepile::workflow
