#pragma once
// A cluster executor: each stage run is a Slurm batch job (sbatch), so a campaign of hundreds of
// local runs spreads over a cluster while the graph, the cache and the campaign table stay the
// runner's. The store must be on a file system the compute nodes share.
#include <chrono>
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

/// Submits each job as `sbatch --parsable` of a script in its work directory that runs the stage
/// with --cpus-per-task = its threads and writes the stage's exit status to `exit_status` (via a
/// temporary name and a rename) when it ends by itself. That file decides a job's exit status;
/// Slurm's own state (squeue while the controller remembers the job, then sacct) decides when a
/// job ended without writing it (TIMEOUT, CANCELLED, NODE_FAIL, OUT_OF_MEMORY, ...), and is named
/// in the completion. While the controller cannot be reached the jobs are waited for, not lost.
/// `scancel` on interruption.
class SlurmExecutor final : public Executor {
 public:
  explicit SlurmExecutor(SlurmOptions options) : options_(std::move(options)) {}
  [[nodiscard]] std::size_t slots() const override { return options_.max_jobs; }
  [[nodiscard]] std::size_t running() const override { return jobs_.size(); }
  void start(const Job& job) override;
  Completion wait_any(std::chrono::duration<double> at_most) override;
  std::vector<Completion> terminate_all() override;

 private:
  struct Submitted {
    std::size_t instance;
    std::filesystem::path status_file;
    std::chrono::steady_clock::time_point started;
    std::chrono::steady_clock::time_point ended_seen{};  ///< when Slurm first reported it ended (or lost)
  };
  using JobMap = std::map<std::string, Submitted>;
  /// One look at every job: the first found ended, if any.
  std::optional<Completion> poll_once();
  /// The completion of a job Slurm reports ended in `state` ("" when neither squeue nor sacct
  /// knows it), once its status file has had its grace to appear.
  std::optional<Completion> ended_without_status(JobMap::iterator it, const std::string& state);
  Completion complete(JobMap::iterator it, int exit_code, std::string ended_as);
  [[nodiscard]] std::string submit(const std::filesystem::path& script) const;
  SlurmOptions options_;
  JobMap jobs_;  // Slurm job id -> job
  std::chrono::steady_clock::time_point unreachable_since_{};
  std::chrono::steady_clock::time_point next_poll_{};
};

/// The batch script of a job (exposed for tests): #SBATCH header, cd, the command, its status.
std::string slurm_script(const Job& job);

}  // namespace tidepile::workflow
