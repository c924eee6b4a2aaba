#include "tidepile/workflow/executor.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "tidepile/core/error.hpp"

extern char** environ;

namespace tidepile::workflow {

namespace {

/// posix_spawn with stdout/stderr redirected to files and the working directory unchanged.
int spawn(const std::vector<std::string>& argv, const std::filesystem::path& out, const std::filesystem::path& err) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw Error(ExitCode::internal, "cannot start " + argv[0]);
  return pid;
}

int exit_code_of(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

void LocalExecutor::start(const Job& job) {
  const int pid = spawn(job.argv, job.stdout_file, job.stderr_file);
  children_[pid] = {job.instance, std::chrono::steady_clock::now()};
}

Completion LocalExecutor::wait_any() {
  int status = 0;
  pid_t pid = -1;
  do {
    pid = ::waitpid(-1, &status, 0);
  } while (pid > 0 && !children_.count(pid));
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

Captured run_and_capture(const std::vector<std::string>& argv) {
  char out_template[] = "/tmp/tidepile-capture-XXXXXX";
  const int fd = ::mkstemp(out_template);
  if (fd < 0) throw Error(ExitCode::internal, "cannot create a temporary file");
  ::close(fd);
  const std::filesystem::path out = out_template, err = std::string(out_template) + ".err";
  int status = 0;
  const int pid = spawn(argv, out, err);
  ::waitpid(pid, &status, 0);
  Captured c{exit_code_of(status), slurp(out), slurp(err)};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return c;
}

}  // namespace tidepile::workflow
