#include "tidepile/workflow/slurm_executor.hpp"

#include <fmt/format.h>

#include <fstream>
#include <thread>

#include "tidepile/core/error.hpp"
#include "tidepile/core/process.hpp"

namespace tidepile::workflow {

namespace fs = std::filesystem;

namespace {

/// A word for sh: single-quoted, with embedded quotes closed and escaped.
std::string quoted(const std::string& word) {
  std::string out = "'";
  for (const char c : word) {
    if (c == '\'') {
      out.append("'\\''");
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  return out;
}

/// The exit status the job script wrote when the stage ended, or -1 while there is none.
int written_exit_status(const std::filesystem::path& status_file) {
  int status = -1;
  if (std::ifstream in(status_file); in >> status) return status;
  return -1;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

std::string slurm_script(const Job& job) {
  std::string command;
  for (const auto& word : job.argv) {
    if (!command.empty()) command.push_back(' ');
    command.append(quoted(word));
  }
  const fs::path status = job.workdir / "exit_status";
  // the stage's streams go where the runner reads them; Slurm's own messages to slurm-<id>.out
  return fmt::format(
      "#!/bin/sh\n#SBATCH --job-name=tidepile-{}\n#SBATCH --cpus-per-task={}\n#SBATCH --output={}\n"
      "cd {} || exit 1\nexport OMP_NUM_THREADS={}\n{} > {} 2> {} < /dev/null\n"
      "status=$?\necho $status > {}.tmp && mv {}.tmp {}\nexit $status\n",
      job.instance, job.threads, (job.workdir / "slurm-%j.out").string(), quoted(job.workdir.string()), job.threads,
      command, quoted(job.stdout_file.string()), quoted(job.stderr_file.string()), quoted(status.string()),
      quoted(status.string()), quoted(status.string()));
}

void SlurmExecutor::start(const Job& job) {
  const fs::path script = job.workdir / "job.sh";
  std::ofstream(script) << slurm_script(job);
  fs::remove(job.workdir / "exit_status");
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  argv.insert(argv.end(), options_.sbatch_args.begin(), options_.sbatch_args.end());
  argv.push_back(script.string());
  const Captured submitted = run_and_capture(argv);
  const std::string id = submitted.out.substr(0, submitted.out.find_first_of(";\n"));
  if (submitted.exit_code != 0 || id.empty())
    throw InputError(fmt::format("sbatch refused {} (exit {}): {}", script.string(), submitted.exit_code,
                                 submitted.err.empty() ? submitted.out : submitted.err));
  jobs_[id] = {job.instance, job.workdir / "exit_status", std::chrono::steady_clock::now()};
}

bool SlurmExecutor::still_queued(const std::string& job_id) const {
  const Captured q = run_and_capture({"squeue", "--noheader", "--format=%i", "--jobs=" + job_id});
  return q.exit_code == 0 && q.out.find(job_id) != std::string::npos;
}

std::optional<Completion> SlurmExecutor::poll_once() {
  for (auto it = jobs_.begin(); it != jobs_.end(); ++it) {
    Submitted& job = it->second;
    const int status = written_exit_status(job.status_file);
    bool done = status >= 0;
    if (!done && !still_queued(it->first)) {
      // left the queue without a status (cancelled, node failure, time limit): failed
      if (job.vanished == std::chrono::steady_clock::time_point{}) job.vanished = std::chrono::steady_clock::now();
      done = seconds_since(job.vanished) > options_.vanished_grace_s;
    }
    if (!done) continue;
    const Completion c{job.instance, status, seconds_since(job.started)};
    jobs_.erase(it);
    return c;
  }
  return std::nullopt;
}

Completion SlurmExecutor::wait_any(std::chrono::duration<double> at_most) {
  if (jobs_.empty()) throw Error(ExitCode::internal, "wait_any with no Slurm job submitted");
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(at_most);
  for (;;) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_poll_) {  // squeue at most once per poll interval, however often we are asked
      next_poll_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(options_.poll_interval_s));
      if (const auto done = poll_once()) {
        next_poll_ = now;  // another job may have ended too: look again at the next call
        return *done;
      }
    }
    if (now >= deadline) return {Completion::none};
    std::this_thread::sleep_for(std::min(next_poll_, deadline) - now);
  }
}

std::vector<Completion> SlurmExecutor::terminate_all() {
  std::vector<Completion> ended;  // jobs that wrote their exit status before the cancel
  std::vector<std::string> argv = {"scancel"};
  for (const auto& [id, job] : jobs_) {
    if (const int status = written_exit_status(job.status_file); status >= 0) {
      ended.push_back({job.instance, status, seconds_since(job.started)});
    } else {
      argv.push_back(id);
    }
  }
  if (argv.size() > 1) (void)run_and_capture(argv);
  jobs_.clear();
  return ended;
}

}  // namespace tidepile::workflow
