#include "tidepile/core/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tidepile/core/error.hpp"
#include "tidepile/core/text_file.hpp"

namespace tidepile {

int spawn_process(const std::vector<std::string>& argv, const std::filesystem::path& out,
                  const std::filesystem::path& err) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  // SIGINT and SIGTERM held back across the fork: one that arrives before the child's exec would
  // otherwise meet the parent's handler in the child (a flag set, nothing more), and the child
  // would run to its end through the runner's stop. The child takes them with their default
  // action once unblocked (a pending one ends it); the parent's handler gets its own.
  sigset_t stop_signals, before;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  ::pthread_sigmask(SIG_BLOCK, &stop_signals, &before);
  const pid_t pid = ::fork();
  if (pid != 0) ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
  if (pid < 0) throw Error(ExitCode::internal, "cannot start " + argv[0]);
  if (pid == 0) {
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::sigprocmask(SIG_SETMASK, &before, nullptr);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);  // the runner died before prctl took effect
    const int in_fd = ::open("/dev/null", O_RDONLY);
    const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (in_fd < 0 || out_fd < 0 || err_fd < 0) ::_exit(127);
    ::dup2(in_fd, STDIN_FILENO);
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  return pid;
}

int exit_code_of(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

Captured run_and_capture(const std::vector<std::string>& argv) {
  char out_template[] = "/tmp/tidepile-capture-XXXXXX";
  const int fd = ::mkstemp(out_template);
  if (fd < 0) throw Error(ExitCode::internal, "cannot create a temporary file");
  ::close(fd);
  const std::filesystem::path out = out_template, err = std::string(out_template) + ".err";
  int status = 0;
  const int pid = spawn_process(argv, out, err);
  ::waitpid(pid, &status, 0);
  Captured c{exit_code_of(status), read_text_file(out).value_or(""), read_text_file(err).value_or("")};
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return c;
}

}  // namespace tidepile
