#include "tidepile/workflow/executor.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <cerrno>
#include <thread>

#include "tidepile/core/error.hpp"
#include "tidepile/core/process.hpp"

namespace tidepile::workflow {

void LocalExecutor::start(const Job& job) {
  const int pid = spawn_process(job.argv, job.stdout_file, job.stderr_file);
  children_[pid] = {job.instance, std::chrono::steady_clock::now()};
}

Completion LocalExecutor::wait_any(std::chrono::duration<double> at_most) {
  // Polled rather than blocking, so the wait can end on time; 20 ms between looks is nothing
  // against a stage's run and costs the runner no measurable CPU.
  const auto deadline = std::chrono::steady_clock::now() + at_most;
  for (;;) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0 && children_.count(pid)) {
      const Completion c = completion(children_.at(pid), status);
      children_.erase(pid);
      return c;
    }
    if (pid > 0) continue;  // a child that is not one of our jobs
    if (pid < 0 && errno != EINTR) throw Error(ExitCode::internal, "waitpid failed with jobs still running");
    if (pid < 0 || std::chrono::steady_clock::now() >= deadline) return {Completion::none, -1, 0, ""};
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

Completion LocalExecutor::completion(const Child& child, int status) {
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - child.started).count();
  return {child.instance, exit_code_of(status), wall, ""};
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
