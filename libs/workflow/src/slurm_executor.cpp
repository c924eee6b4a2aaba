#include "tidepile/workflow/slurm_executor.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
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

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

/// The states in which Slurm has stopped a job for good (squeue's %T, sacct's State).
bool is_final_state(const std::string& state) {
  static const std::set<std::string> final_states = {"COMPLETED", "FAILED",    "CANCELLED",     "TIMEOUT",
                                                     "NODE_FAIL", "PREEMPTED", "OUT_OF_MEMORY", "BOOT_FAIL",
                                                     "DEADLINE",  "REVOKED",   "SPECIAL_EXIT"};
  return final_states.count(state) > 0;
}

/// The words of a client's answer that say the controller could not be reached (a restarting
/// slurmctld), as opposed to a refusal.
bool controller_unreachable(const Captured& c) {
  const std::string text = c.err + c.out;
  for (const char* sign : {"Unable to contact slurm controller", "Socket timed out", "Connection refused",
                           "Zero Bytes were transmitted", "Transport endpoint is not connected"})
    if (text.find(sign) != std::string::npos) return true;
  return false;
}

/// Job id -> state of those the controller holds (ended ones for MinJobAge); nullopt when it
/// cannot be reached.
std::optional<std::map<std::string, std::string>> queue_states(const std::vector<std::string>& ids) {
  std::string list;
  for (const auto& id : ids) list += (list.empty() ? "" : ",") + id;
  const Captured q = run_and_capture({"squeue", "--noheader", "--states=all", "--format=%i|%T", "--jobs=" + list});
  std::map<std::string, std::string> states;
  if (q.exit_code != 0) {  // squeue fails when it knows none of the ids, too
    if (q.err.find("Invalid job id") != std::string::npos) return states;
    return std::nullopt;
  }
  std::istringstream lines(q.out);
  for (std::string line; std::getline(lines, line);)
    if (const auto bar = line.find('|'); bar != std::string::npos) states[line.substr(0, bar)] = line.substr(bar + 1);
  return states;
}

/// sacct's state of a job the controller no longer holds ("CANCELLED by 0" -> "CANCELLED"); ""
/// where accounting is off or does not know it.
std::string accounted_state(const std::string& id) {
  const Captured a = run_and_capture({"sacct", "-X", "--noheader", "--parsable2", "--format=State", "-j", id});
  if (a.exit_code != 0) return "";
  const std::string first = a.out.substr(0, a.out.find('\n'));
  return first.substr(0, first.find(' '));
}

/// The #SBATCH lines of a job's resources beyond its threads.
std::string resource_lines(const Job& job) {
  std::string lines;
  if (job.memory_mb > 0) lines += fmt::format("#SBATCH --mem={}M\n", static_cast<long long>(std::ceil(job.memory_mb)));
  if (job.time_limit_s > 0) {  // minutes:seconds, which Slurm rounds up to the minute
    const auto s = static_cast<long long>(std::ceil(job.time_limit_s));
    lines += fmt::format("#SBATCH --time={}:{:02d}\n", s / 60, s % 60);
  }
  return lines;
}

}  // namespace

std::string slurm_script(const Job& job) {
  std::string command;
  for (const auto& word : job.argv) {
    if (!command.empty()) command.push_back(' ');
    command.append(quoted(word));
  }
  const fs::path status = job.workdir / "exit_status";
  // the stage's streams go where the runner reads them (its log appended to: a resumed stage's
  // keeps every segment); Slurm's own messages to slurm-<id>.out
  return fmt::format(
      "#!/bin/sh\n#SBATCH --job-name=tidepile-{}\n#SBATCH --cpus-per-task={}\n#SBATCH --output={}\n{}"
      "cd {} || exit 1\nexport OMP_NUM_THREADS={}\n{} > {} 2>> {} < /dev/null\n"
      "status=$?\necho $status > {}.tmp && mv {}.tmp {}\nexit $status\n",
      job.instance, job.threads, (job.workdir / "slurm-%j.out").string(), resource_lines(job),
      quoted(job.workdir.string()), job.threads, command, quoted(job.stdout_file.string()),
      quoted(job.stderr_file.string()), quoted(status.string()), quoted(status.string()), quoted(status.string()));
}

void SlurmExecutor::start(const Job& job) {
  const fs::path script = job.workdir / "job.sh";
  std::ofstream(script) << slurm_script(job);
  fs::remove(job.workdir / "exit_status");
  jobs_[submit(script)] = {job.instance, job.workdir / "exit_status", std::chrono::steady_clock::now()};
}

/// sbatch, retried while the controller cannot be reached; the job id.
std::string SlurmExecutor::submit(const fs::path& script) const {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  argv.insert(argv.end(), options_.sbatch_args.begin(), options_.sbatch_args.end());
  argv.push_back(script.string());
  const auto since = std::chrono::steady_clock::now();
  for (;;) {
    const Captured submitted = run_and_capture(argv);
    const std::string id = submitted.out.substr(0, submitted.out.find_first_of(";\n"));
    if (submitted.exit_code == 0 && !id.empty()) return id;
    if (!controller_unreachable(submitted) || seconds_since(since) > options_.controller_wait_s)
      throw InputError(fmt::format("sbatch refused {} (exit {}): {}", script.string(), submitted.exit_code,
                                   submitted.err.empty() ? submitted.out : submitted.err));
    spdlog::warn("sbatch: the Slurm controller cannot be reached; trying again");
    std::this_thread::sleep_for(seconds(std::min(5.0, options_.poll_interval_s)));
  }
}

Completion SlurmExecutor::complete(JobMap::iterator it, int exit_code, std::string ended_as) {
  Completion c{it->second.instance, exit_code, seconds_since(it->second.started), std::move(ended_as)};
  jobs_.erase(it);
  return c;
}

std::optional<Completion> SlurmExecutor::ended_without_status(JobMap::iterator it, const std::string& state) {
  Submitted& job = it->second;
  if (job.ended_seen == std::chrono::steady_clock::time_point{}) job.ended_seen = std::chrono::steady_clock::now();
  // A job that ran its script to the end (COMPLETED, FAILED) or that Slurm has lost wrote its
  // status file, which may lag on a network file system; one Slurm killed wrote none.
  const bool script_ended = state.empty() || state == "COMPLETED" || state == "FAILED";
  if (script_ended && seconds_since(job.ended_seen) <= options_.vanished_grace_s) return std::nullopt;
  if (const int status = written_exit_status(job.status_file); status >= 0) return complete(it, status, "");
  return complete(it, -1,
                  state.empty() ? "out of Slurm's sight (neither squeue nor sacct knows job " + it->first + ")"
                                : "as Slurm job " + it->first + " " + state);
}

std::optional<Completion> SlurmExecutor::poll_once() {
  std::vector<std::string> ids;
  for (auto it = jobs_.begin(); it != jobs_.end(); ++it) {
    if (const int status = written_exit_status(it->second.status_file); status >= 0) return complete(it, status, "");
    ids.push_back(it->first);
  }
  const auto states = queue_states(ids);
  if (!states) {  // a restarting controller: the jobs run on, and are looked for again
    if (unreachable_since_ == std::chrono::steady_clock::time_point{}) {
      unreachable_since_ = std::chrono::steady_clock::now();
      spdlog::warn("squeue: the Slurm controller cannot be reached; waiting for it");
    }
    return std::nullopt;
  }
  if (unreachable_since_ != std::chrono::steady_clock::time_point{})
    spdlog::info("squeue: the Slurm controller is back");
  unreachable_since_ = {};
  for (auto it = jobs_.begin(); it != jobs_.end(); ++it) {
    const auto held = states->find(it->first);
    const std::string state = held != states->end() ? held->second : accounted_state(it->first);
    if (!state.empty() && !is_final_state(state)) {
      it->second.ended_seen = {};  // pending, running, completing, requeued
      continue;
    }
    if (auto done = ended_without_status(it, state)) return done;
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
      next_poll_ = now + seconds(options_.poll_interval_s);
      if (const auto done = poll_once()) {
        next_poll_ = now;  // another job may have ended too: look again at the next call
        return *done;
      }
    }
    if (now >= deadline) return {Completion::none, -1, 0, ""};
    std::this_thread::sleep_for(std::min(next_poll_, deadline) - now);
  }
}

std::vector<Completion> SlurmExecutor::terminate_all() {
  std::vector<std::string> argv = {"scancel"};
  for (const auto& [id, job] : jobs_)
    if (written_exit_status(job.status_file) < 0) argv.push_back(id);
  if (argv.size() > 1) {
    (void)run_and_capture(argv);
    // A job may end by itself between the last look and the cancel: once Slurm has stopped the
    // cancelled ones, each status file (written only by a stage that ended on its own) says which.
    const std::vector<std::string> cancelled(argv.begin() + 1, argv.end());
    const auto since = std::chrono::steady_clock::now();
    while (seconds_since(since) < options_.cancel_wait_s) {
      const auto states = queue_states(cancelled);
      if (states && std::all_of(states->begin(), states->end(), [](const auto& s) { return is_final_state(s.second); }))
        break;
      std::this_thread::sleep_for(seconds(0.2));
    }
  }
  std::vector<Completion> ended;
  for (const auto& [id, job] : jobs_)
    if (const int status = written_exit_status(job.status_file); status >= 0)
      ended.push_back({job.instance, status, seconds_since(job.started), ""});
  jobs_.clear();
  return ended;
}

}  // namespace tidepile::workflow
