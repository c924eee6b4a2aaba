#pragma once
// A cluster executor: each stage run is a Slurm batch job (sbatch), so a campaign of hundreds of
// local runs spreads over a cluster while the graph, the cache and the campaign table stay the
// runner's. The store must be on a file system the compute nodes share.
#include <chrono>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tidepile/workflow/executor.hpp"

namespace tidepile::workflow {

struct SlurmOptions {
  std::size_t max_jobs = 1;              ///< jobs queued or running at once (-j)
  std::vector<std::string> sbatch_args;  ///< extra sbatch arguments (partition, account, time limit, ...)
  double poll_interval_s = 10;           ///< how often finished jobs are looked for
  /// Where the executor keeps its ledger of submitted jobs (jobs/<cache key>), the job arrays'
  /// scripts and Slurm's own output files: the store's slurm/ directory, on the shared file system.
  std::filesystem::path ledger_dir;
  /// How long a ready stage run waits for others of its stage, to be submitted with them as one
  /// job array (one sbatch for a matrix stage's instances); none waits while nothing else runs.
  double array_window_s = 30;
  std::size_t max_array_size = 1000;  ///< tasks per array at most (Slurm's MaxArraySize is 1001 by default)
  /// A job whose script Slurm reports ended (COMPLETED, FAILED), or that neither squeue nor sacct
  /// knows, without its exit status file is failed after this long (the file may lag on a
  /// network file system); one that Slurm killed (TIMEOUT, CANCELLED, ...) at once.
  double vanished_grace_s = 60;
  /// After scancel, how long the cancelled jobs are waited for to stop (Slurm's KillWait, 30 s by
  /// default, lies between its SIGTERM and SIGKILL), so that a job that ended by itself just
  /// before the cancel is still seen by its status file.
  double cancel_wait_s = 45;
  /// How long sbatch is retried while the controller cannot be reached (a restarting slurmctld).
  double controller_wait_s = 600;
};

/// Submits the ready runs of a stage together, as one `sbatch --parsable --array` (a single run
/// as a plain job), each task running its run's script in its work directory: the stage with
/// --cpus-per-task = its threads, its exit status written to `exit_status` (via a temporary name
/// and a rename) when it ends by itself. That file decides a job's exit status; Slurm's own state
/// (squeue while the controller remembers the job, then sacct) decides when a job ended without
/// writing it, or was killed by a signal (TIMEOUT, CANCELLED, NODE_FAIL, OUT_OF_MEMORY, ...), and
/// is named in the completion, with Slurm's messages appended to the stage's log. While the
/// controller cannot be reached the jobs are waited for, not lost. Each submitted job is in the
/// ledger until it is seen to end, so that a runner killed outright leaves jobs that the next
/// run adopts (adoptable()). `scancel` on interruption.
class SlurmExecutor final : public Executor {
 public:
  explicit SlurmExecutor(SlurmOptions options);
  [[nodiscard]] std::size_t slots() const override { return options_.max_jobs; }
  [[nodiscard]] std::size_t running() const override { return jobs_.size() + ready_.size() + ended_.size(); }
  void start(const Job& job) override;
  Completion wait_any(std::chrono::duration<double> at_most) override;
  std::vector<Completion> terminate_all() override;
  std::map<std::string, std::filesystem::path> adoptable() override;
  std::optional<std::filesystem::path> adoptable_workdir(const std::string& key) override;

 private:
  struct Submitted {
    std::size_t instance;
    std::string key;
    std::filesystem::path workdir;
    std::filesystem::path stderr_file;
    std::chrono::steady_clock::time_point started;
    std::chrono::steady_clock::time_point ended_seen{};  ///< when Slurm first reported it ended (or lost)
    /// The job of `job`, submitted (or adopted) now.
    explicit Submitted(const Job& job)
        : instance(job.instance),
          key(job.key),
          workdir(job.workdir),
          stderr_file(job.stderr_file),
          started(std::chrono::steady_clock::now()) {}
  };
  struct Ready {
    Job job;
    std::chrono::steady_clock::time_point since;
  };
  using JobMap = std::map<std::string, Submitted>;
  /// One look at every job: those found ended join `ended_`.
  void poll_once();
  /// The completion of a job whose script wrote `status` (-1: none) and that Slurm reports in
  /// `state` ("" when neither squeue nor sacct knows it), once Slurm has had its say; nullopt
  /// while it may still.
  std::optional<Completion> settle(JobMap::iterator it, int status, const std::string& state);
  Completion complete(JobMap::iterator it, int exit_code, std::string ended_as);
  /// Submits the ready runs whose wait is over (all of them with `now`): one sbatch per stage.
  void submit_ready(bool now);
  void submit_group(const std::vector<Job>& group);
  [[nodiscard]] std::string sbatch(const std::vector<std::string>& args, const std::filesystem::path& script);
  void record(const std::string& id, const Job& job);
  [[nodiscard]] std::filesystem::path slurm_output(const std::string& id) const;
  SlurmOptions options_;
  JobMap jobs_;                                   // Slurm job id ("123", "123_4") -> job
  std::vector<Ready> ready_;                      // started, not yet submitted
  std::deque<Completion> ended_;                  // seen to end, not yet handed out
  std::map<std::string, std::string> adoptable_;  // cache key -> job id of an earlier run's
  std::chrono::steady_clock::time_point unreachable_since_{};
  std::chrono::steady_clock::time_point next_poll_{};
};

}  // namespace tidepile::workflow
