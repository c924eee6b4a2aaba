#include "tidepile/workflow/slurm_executor.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "tidepile/core/error.hpp"
#include "tidepile/core/process.hpp"
#include "tidepile/core/text_file.hpp"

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

/// The array job of a task id ("123_4" -> "123"); a plain job's id is its own.
std::string array_of(const std::string& id) { return id.substr(0, id.find('_')); }

/// Job id ("123", "123_4" for an array's task) -> state of those the controller holds (ended ones
/// for MinJobAge); nullopt when it cannot be reached.
std::optional<std::map<std::string, std::string>> queue_states(const std::vector<std::string>& ids) {
  std::set<std::string> arrays;
  for (const auto& id : ids) arrays.insert(array_of(id));
  std::string list;
  for (const auto& id : arrays) list += (list.empty() ? "" : ",") + id;
  const Captured q =
      run_and_capture({"squeue", "--noheader", "--array", "--states=all", "--format=%i|%T", "--jobs=" + list});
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

/// A job's state: the controller's while it holds the job, else accounting's ("" if neither).
std::string state_of(const std::map<std::string, std::string>& held, const std::string& id) {
  const auto it = held.find(id);
  return it != held.end() ? it->second : accounted_state(id);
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

/// The #SBATCH header of a job, or of an array whose tasks all share `job`'s stage and resources.
std::string batch_header(const Job& job, const fs::path& slurm_output) {
  // --no-requeue: a job on a failed node is not run again behind the runner's back; the runner
  // decides (the workflow's `resubmits`)
  return fmt::format(
      "#!/bin/sh\n#SBATCH --job-name=tidepile-{}\n#SBATCH --cpus-per-task={}\n#SBATCH --output={}\n"
      "#SBATCH --no-requeue\n{}",
      job.stage, job.threads, slurm_output.string(), resource_lines(job));
}

/// Written whole or not at all: a ledger entry read by a runner killed mid-write is never torn.
void write_atomically(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  std::ofstream(tmp) << text;
  fs::rename(tmp, file);
}

/// The batch script of a job: #SBATCH header, cd, the command, its exit status written by a rename.
std::string slurm_script(const Job& job, const fs::path& slurm_output) {
  std::string command;
  for (const auto& word : job.argv) {
    if (!command.empty()) command.push_back(' ');
    command.append(quoted(word));
  }
  const fs::path status = job.workdir / "exit_status";
  // the stage's streams go where the runner reads them (its log appended to: a resumed stage's
  // keeps every segment); Slurm's own messages to `slurm_output`
  return fmt::format(
      "{}cd {} || exit 1\nexport OMP_NUM_THREADS={}\n{} > {} 2>> {} < /dev/null\n"
      "status=$?\necho $status > {}.tmp && mv {}.tmp {}\nexit $status\n",
      batch_header(job, slurm_output), quoted(job.workdir.string()), job.threads, command,
      quoted(job.stdout_file.string()), quoted(job.stderr_file.string()), quoted(status.string()),
      quoted(status.string()), quoted(status.string()));
}

/// A ledger entry (slurm/jobs/<key>): the job id and its work directory; none while it is unreadable.
struct LedgerEntry {
  std::string id;
  fs::path workdir;
};
std::optional<LedgerEntry> read_ledger_entry(const fs::path& file) {
  std::ifstream in(file);
  LedgerEntry entry;
  std::string workdir;
  if (!std::getline(in, entry.id) || !std::getline(in, workdir)) return std::nullopt;
  entry.workdir = workdir;
  return entry;
}

}  // namespace

SlurmExecutor::SlurmExecutor(SlurmOptions options) : options_(std::move(options)) {
  if (options_.ledger_dir.empty()) throw Error(ExitCode::internal, "SlurmExecutor without a ledger directory");
  for (const char* sub : {"jobs", "arrays", "out"}) fs::create_directories(options_.ledger_dir / sub);
}

fs::path SlurmExecutor::slurm_output(const std::string& id) const {
  return options_.ledger_dir / "out" / ("slurm-" + id + ".out");  // sbatch's slurm-%j.out, slurm-%A_%a.out
}

void SlurmExecutor::start(const Job& job) {
  if (const auto earlier = adoptable_.find(job.key); earlier != adoptable_.end()) {
    jobs_.insert_or_assign(earlier->second, Submitted(job));
    adoptable_.erase(earlier);
    return;
  }
  std::ofstream(job.workdir / "job.sh") << slurm_script(job, options_.ledger_dir / "out" / "slurm-%j.out");
  fs::remove(job.workdir / "exit_status");
  ready_.push_back({job, std::chrono::steady_clock::now()});
}

void SlurmExecutor::submit_ready(bool now) {
  if (ready_.empty()) return;
  const auto oldest = std::min_element(ready_.begin(), ready_.end(), [](const Ready& a, const Ready& b) {
                        return a.since < b.since;
                      })->since;
  if (!now && seconds_since(oldest) < options_.array_window_s) return;
  // one array per stage and resources, in the order the runs became ready
  std::vector<std::vector<Job>> groups;
  std::map<std::tuple<std::string, int, double, double>, std::size_t> group_of;
  for (Ready& r : ready_) {
    const auto what = std::make_tuple(r.job.stage, r.job.threads, r.job.memory_mb, r.job.time_limit_s);
    const auto [at, fresh] = group_of.try_emplace(what, groups.size());
    if (fresh || groups[at->second].size() >= options_.max_array_size) {
      at->second = groups.size();
      groups.emplace_back();
    }
    groups[at->second].push_back(std::move(r.job));
  }
  ready_.clear();
  for (const auto& group : groups) submit_group(group);
}

void SlurmExecutor::submit_group(const std::vector<Job>& group) {
  if (group.size() == 1) {
    record(sbatch({}, group.front().workdir / "job.sh"), group.front());
    return;
  }
  std::string script = batch_header(group.front(), options_.ledger_dir / "out" / "slurm-%A_%a.out");
  script += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (std::size_t k = 0; k < group.size(); ++k)
    script += fmt::format("{}) exec sh {} ;;\n", k, quoted((group[k].workdir / "job.sh").string()));
  script += "esac\necho \"tidepile: no task $SLURM_ARRAY_TASK_ID in this array\" >&2\nexit 1\n";
  const fs::path file = options_.ledger_dir / "arrays" / (group.front().key.substr(0, 16) + ".sh");
  std::ofstream(file) << script;
  const std::string id = sbatch({fmt::format("--array=0-{}", group.size() - 1)}, file);
  fs::remove(file);  // sbatch keeps its own copy
  for (std::size_t k = 0; k < group.size(); ++k) record(id + "_" + std::to_string(k), group[k]);
}

void SlurmExecutor::record(const std::string& id, const Job& job) {
  jobs_.insert_or_assign(id, Submitted(job));
  write_atomically(options_.ledger_dir / "jobs" / job.key,
                   fmt::format("{}\n{}\n{}\n", id, job.workdir.string(), job.stderr_file.string()));
}

/// sbatch, retried while the controller cannot be reached; the job id.
std::string SlurmExecutor::sbatch(const std::vector<std::string>& args, const fs::path& script) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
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
  const Submitted& job = it->second;
  // Slurm's own messages (a time limit, an out-of-memory kill) go to the stage's log
  if (const auto said = read_text_file(slurm_output(it->first)); said && !said->empty() && fs::exists(job.workdir))
    std::ofstream(job.stderr_file, std::ios::app) << "== Slurm (job " << it->first << ") ==\n" << *said;
  fs::remove(slurm_output(it->first));
  fs::remove(options_.ledger_dir / "jobs" / job.key);
  Completion c{job.instance, exit_code, seconds_since(job.started), std::move(ended_as)};
  jobs_.erase(it);
  return c;
}

std::optional<Completion> SlurmExecutor::settle(JobMap::iterator it, int status, const std::string& state) {
  Submitted& job = it->second;
  if (job.ended_seen == std::chrono::steady_clock::time_point{}) job.ended_seen = std::chrono::steady_clock::now();
  const bool in_grace = seconds_since(job.ended_seen) <= options_.vanished_grace_s;
  const bool killed_by_slurm = !state.empty() && is_final_state(state) && state != "COMPLETED" && state != "FAILED";
  const std::string as_slurm_says = "as Slurm job " + it->first + " " + state;
  if (status >= 0) {  // the stage was killed by a signal (128 + its number): Slurm says why once the job ends
    if (!state.empty() && !is_final_state(state) && in_grace) return std::nullopt;
    return complete(it, status, killed_by_slurm ? as_slurm_says : "");
  }
  // A job that ran its script to the end (COMPLETED, FAILED) or that Slurm has lost wrote its
  // status file, which may lag on a network file system; one Slurm killed wrote none.
  if (!killed_by_slurm && in_grace) return std::nullopt;
  if (const int written = written_exit_status(job.workdir / "exit_status"); written >= 0)
    return complete(it, written, killed_by_slurm ? as_slurm_says : "");
  return complete(
      it, -1,
      state.empty() ? "out of Slurm's sight (neither squeue nor sacct knows job " + it->first + ")" : as_slurm_says);
}

void SlurmExecutor::poll_once() {
  std::vector<std::string> ids;
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    const int status = written_exit_status(it->second.workdir / "exit_status");
    if (status >= 0 && status < 128) {  // ended by itself
      ended_.push_back(complete(it++, status, ""));
      continue;
    }
    ids.push_back(it->first);
    ++it;
  }
  if (ids.empty()) return;
  const auto states = queue_states(ids);
  if (!states) {  // a restarting controller: the jobs run on, and are looked for again
    if (unreachable_since_ == std::chrono::steady_clock::time_point{}) {
      unreachable_since_ = std::chrono::steady_clock::now();
      spdlog::warn("squeue: the Slurm controller cannot be reached; waiting for it");
    }
    return;
  }
  if (unreachable_since_ != std::chrono::steady_clock::time_point{})
    spdlog::info("squeue: the Slurm controller is back");
  unreachable_since_ = {};
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    const std::string state = state_of(*states, it->first);
    const int status = written_exit_status(it->second.workdir / "exit_status");
    if (status < 0 && !state.empty() && !is_final_state(state)) {
      (it++)->second.ended_seen = {};  // pending, running, completing, requeued
      continue;
    }
    const auto next = std::next(it);
    if (auto done = settle(it, status, state)) ended_.push_back(*done);  // settle erased it
    it = next;
  }
}

Completion SlurmExecutor::wait_any(std::chrono::duration<double> at_most) {
  if (running() == 0) throw Error(ExitCode::internal, "wait_any with no Slurm job started");
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(at_most);
  for (;;) {
    if (!ended_.empty()) {  // one look finds every job that ended: handed out one per call
      const Completion c = ended_.front();
      ended_.pop_front();
      if (ended_.empty()) next_poll_ = {};  // their dependents, started by now, may go at once
      return c;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_poll_) {  // squeue at most once per poll interval, however often we are asked
      next_poll_ = now + seconds(options_.poll_interval_s);
      poll_once();
      if (!ended_.empty()) continue;
      // every ended job seen, and its dependents started: while nothing else runs, no more will
      // join those ready, so they go now
      submit_ready(jobs_.empty());
    }
    if (now >= deadline) return {Completion::none, -1, 0, ""};
    std::this_thread::sleep_for(std::min(next_poll_, deadline) - now);
  }
}

std::vector<Completion> SlurmExecutor::terminate_all() {
  ready_.clear();                                               // never submitted
  std::vector<Completion> ended(ended_.begin(), ended_.end());  // seen to end, not yet handed out
  ended_.clear();
  std::vector<std::string> argv = {"scancel"};
  for (const auto& [id, job] : jobs_)
    if (written_exit_status(job.workdir / "exit_status") < 0) argv.push_back(id);
  std::optional<std::map<std::string, std::string>> states;
  if (argv.size() > 1) {
    (void)run_and_capture(argv);
    // A job may end by itself between the last look and the cancel: once Slurm has stopped the
    // cancelled ones, each status file (written only by a stage that ended on its own) says which.
    const std::vector<std::string> cancelled(argv.begin() + 1, argv.end());
    const auto since = std::chrono::steady_clock::now();
    while (seconds_since(since) < options_.cancel_wait_s) {
      states = queue_states(cancelled);
      if (states && std::all_of(states->begin(), states->end(), [](const auto& s) { return is_final_state(s.second); }))
        break;
      std::this_thread::sleep_for(seconds(0.2));
    }
  }
  const auto still_running = [&states](const std::string& id) {
    const auto held = states ? states->find(id) : std::map<std::string, std::string>::iterator{};
    return states && held != states->end() && !is_final_state(held->second);
  };
  for (auto it = jobs_.begin(); it != jobs_.end();) {
    const int status = written_exit_status(it->second.workdir / "exit_status");
    if (status < 0 && still_running(it->first)) {
      ++it;  // the cancel did not take (an unreachable controller): left in the ledger for the next run
      continue;
    }
    const Completion c = complete(it++, status, "");
    if (status >= 0) ended.push_back(c);
  }
  jobs_.clear();
  return ended;
}

std::optional<fs::path> SlurmExecutor::adoptable_workdir(const std::string& key) {
  const auto earlier = adoptable_.find(key);
  if (earlier == adoptable_.end()) return std::nullopt;
  // still in the ledger as it was: not seen to end meanwhile by another runner on this store
  if (const auto entry = read_ledger_entry(options_.ledger_dir / "jobs" / key); entry && entry->id == earlier->second)
    return entry->workdir;
  adoptable_.erase(earlier);
  return std::nullopt;
}

std::map<std::string, fs::path> SlurmExecutor::adoptable() {
  std::map<std::string, LedgerEntry> entries;  // by cache key
  for (const auto& e : fs::directory_iterator(options_.ledger_dir / "jobs"))
    if (e.path().extension() != ".tmp")
      if (auto entry = read_ledger_entry(e.path())) entries.emplace(e.path().filename().string(), std::move(*entry));
  std::map<std::string, fs::path> out;
  if (entries.empty()) return out;
  std::vector<std::string> ids;
  for (const auto& [key, e] : entries) ids.push_back(e.id);
  const auto states = queue_states(ids);
  for (const auto& [key, e] : entries) {
    const std::string state = states ? state_of(*states, e.id) : "";
    const bool alive = !states || (!state.empty() && !is_final_state(state));  // unreachable: assume so
    if (alive || written_exit_status(e.workdir / "exit_status") >= 0) {
      out[key] = e.workdir;
      adoptable_[key] = e.id;
    } else {
      fs::remove(options_.ledger_dir / "jobs" / key);  // ended unseen without a result: run afresh
    }
  }
  return out;
}

}  // namespace tidepile::workflow
