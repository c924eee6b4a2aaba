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
  /// A job that left the queue (squeue no longer lists it) without writing its exit status is
  /// failed after this long (the exit file may lag on a network file system).
  double vanished_grace_s = 60;
};

/// Submits each job as `sbatch --parsable` of a script in its work directory that runs the stage
/// with --cpus-per-task = its threads and writes the stage's exit status to `exit_status` (via a
/// temporary name and a rename) when it ends; polls for those files; `scancel` on interruption.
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
    std::chrono::steady_clock::time_point vanished{};  ///< when squeue first stopped listing it
  };
  [[nodiscard]] bool still_queued(const std::string& job_id) const;
  /// One look at every job: the first found ended, if any.
  std::optional<Completion> poll_once();
  SlurmOptions options_;
  std::map<std::string, Submitted> jobs_;  // Slurm job id -> job
  std::chrono::steady_clock::time_point next_poll_{};
};

/// The batch script of a job (exposed for tests): #SBATCH header, cd, the command, its status.
std::string slurm_script(const Job& job);

}  // namespace tidepile::workflow
