#pragma once
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/workflow/executor.hpp"
#include "tidepile/workflow/graph.hpp"
#include "tidepile/workflow/run_progress.hpp"
#include "tidepile/workflow/store.hpp"
#include "tidepile/workflow/workflow_file.hpp"

namespace tidepile::workflow {

struct RunOptions {
  std::size_t jobs = 1;                           ///< stages run at once
  int threads = 0;                                ///< threads shared by the running stages (0: all cores)
  std::set<std::string> force;                    ///< stage names to rerun even when cached
  std::vector<std::filesystem::path> stage_path;  ///< where tidepile-<run> executables are looked up first
  /// Called about every progress_interval_s while stages run, with where the run stands (the
  /// runner's app shows it: in place on a terminal, as lines in a log).
  std::function<void(const RunSnapshot&)> on_progress{};
  double progress_interval_s = 1.0;
};

enum class Status { cached, will_run, ran, failed, skipped };
std::string to_string(Status status);

/// What happened (or, for a dry run, would happen) to one instance, and why.
struct Outcome {
  Status status = Status::will_run;
  std::string reason;  ///< "cached", "new", "parameters changed", "input changed (sandpile)", ...
  std::string key;     ///< cache key ("" when an input is not built yet)
  double wall_s = 0;
  std::filesystem::path output;  ///< the artifact in the store
  std::string message;           ///< for failures: the stage's last error lines
};

/// An executable a workflow stage runs, as the runner learnt it from the executable itself.
struct StageTool {
  std::filesystem::path exe;
  std::string version;  ///< the label (`--version`'s first line)
  std::string code;     ///< the code identity (its "code" line; the label for stages without one)
  bool writes_artifact = true;
  bool resumable = false;  ///< accepts --resume: continues from the checkpoint in its work directory
  /// The --in names it takes (`--emit-schema inputs`); not known for a stage that cannot say.
  struct Input {
    std::string name;
    bool required = false;
    bool gathered = false;
  };
  std::optional<std::vector<Input>> inputs{};
};

/// Plans and runs one expanded workflow against its store.
/// Layout of the runner's campaign.h5 ("tidepile.campaign"): one row per matrix point, per stage its
/// status, run time and the error estimates and /summary scalars of its artifact.
const artifact::Layout& campaign_layout();

class Runner {
 public:
  Runner(const Workflow& workflow, const Graph& graph, RunOptions options);
  /// Status and reason of every instance without running anything (--dry-run, status).
  std::vector<Outcome> plan();
  /// What a plan's instances to run will cost, from the stages' recorded run times: each instance
  /// at its own last run time where the last run recorded it, else at the median of its stage's
  /// recorded instances; `unknown` counts those of a stage with no record.
  struct CostEstimate {
    double stage_s = 0;
    std::size_t to_run = 0, unknown = 0;
  };
  [[nodiscard]] CostEstimate estimate(const std::vector<Outcome>& plan) const;
  /// One instance's expected run time: its own last one where recorded, else the median of its
  /// stage's recorded instances; NaN when its stage has no record.
  [[nodiscard]] double expected_s(std::size_t instance) const;
  /// Runs what is not cached, in dependency order (of the ready runs, those furthest down the
  /// graph first: a campaign's rows complete one by one), in parallel on `executor`; a failed
  /// instance skips only its dependents. Writes the run's manifest, link tree and campaign table.
  std::vector<Outcome> run(Executor& executor);

  [[nodiscard]] const Store& store() const { return store_; }
  [[nodiscard]] std::filesystem::path run_dir() const;  ///< <store>/runs/<workflow name>
  [[nodiscard]] std::filesystem::path run_index() const { return run_dir() / "index.html"; }

 private:
  const StageTool& tool(const std::string& run);
  /// Every stage's `inputs:` against what its executable takes (unknown names, a gather into a
  /// single input, a required input missing): an InputError naming file:line before anything runs.
  void check_inputs();
  const std::string& canonical_params(std::size_t instance);
  /// The entry exists and its output is still what was published (checked once per run per key);
  /// a broken entry is removed, with a warning naming the instance, so that it is rebuilt.
  bool usable(const std::string& key, const std::string& label);
  /// outputs/ of the run directory, switched whole to a new tree of relative links.
  void publish_link_tree(const std::vector<Outcome>& outcomes) const;
  std::optional<std::map<std::string, std::string>> input_hashes(std::size_t instance,
                                                                 const std::vector<Outcome>& outcomes,
                                                                 std::string& pending_input);
  std::string reason_for(std::size_t instance, const EntryMeta& ingredients) const;
  EntryMeta ingredients(std::size_t instance, const std::map<std::string, std::string>& hashes);
  Job make_job(std::size_t instance, const std::filesystem::path& workdir, const std::vector<Outcome>& outcomes);
  void finish(std::size_t instance, const Completion& done, std::vector<Outcome>& outcomes);
  /// Publishes a job that ended cleanly as the run was being stopped (nothing finished is lost).
  void keep_if_finished(const Completion& done, std::vector<Outcome>& outcomes);
  /// A stage that Slurm stopped at its time limit goes on from its checkpoint, and one whose node
  /// failed or that was preempted is submitted again, while its workflow's `resubmits` allow:
  /// true when it was submitted again.
  bool resubmit_after_batch_stop(const Completion& done, Executor& executor, std::vector<Outcome>& outcomes);
  void write_records(const std::vector<Outcome>& outcomes) const;
  void write_campaign_table(const std::vector<Outcome>& outcomes) const;
  /// index.html of the run directory: the run's provenance, one row per instance (status, run
  /// time, links to its artifact, log and parameters), links to the manifest, the campaign table
  /// and the report pages. Every link relative, through outputs/ (run_index.cpp).
  void write_run_index(const std::vector<Outcome>& outcomes) const;
  void clean_stale_workdirs() const;
  /// The running stages (with their logs' latest progress) and the cost of those still waiting.
  [[nodiscard]] RunSnapshot snapshot(const std::vector<std::size_t>& waiting, std::size_t slots,
                                     double elapsed_s) const;

  const Workflow& workflow_;
  const Graph& graph_;
  RunOptions options_;
  Store store_;
  Store::Lock lease_;  ///< held while this runner lives: gc keeps what it publishes and uses
  std::map<std::string, StageTool> tools_;
  std::map<std::size_t, std::string> params_;
  std::set<std::string> verified_;
  std::map<std::size_t, std::filesystem::path> workdirs_;  ///< of the running instances
  std::set<std::filesystem::path> adoptable_;              ///< work directories of an earlier run's batch jobs
  std::map<std::size_t, int> resubmitted_;                 ///< times each was submitted again
  std::map<std::size_t, std::chrono::steady_clock::time_point> started_at_;
  std::map<std::size_t, EntryMeta> building_;
  std::map<std::size_t, Store::Lock> locks_;
  std::map<std::string, EntryMeta> previous_;     ///< last run's record per instance label
  std::map<std::string, double> stage_median_s_;  ///< per stage, the median of its recorded run times
  std::set<std::size_t> likely_cached_;           ///< instances whose last entry was in the store when the run began
};

/// Set by SIGINT/SIGTERM while a run is in progress; the run stops its jobs and returns.
bool interrupted();
void install_interrupt_handlers();

}  // namespace tidepile::workflow
