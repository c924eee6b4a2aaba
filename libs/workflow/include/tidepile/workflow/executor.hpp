#pragma once
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tidepile::workflow {

/// One stage run to execute: a command line, where its output streams go, where it runs.
struct Job {
  std::size_t instance = 0;
  std::string stage;  ///< its stage's name (a cluster submits a stage's ready instances together)
  std::string key;    ///< its cache key (a cluster's ledger of submitted jobs is kept by it)
  std::vector<std::string> argv;
  std::filesystem::path workdir;
  std::filesystem::path stdout_file;
  std::filesystem::path stderr_file;
  int threads = 1;
  double memory_mb = 0;     ///< asked of a cluster (0: its default); local processes ignore it
  double time_limit_s = 0;  ///< asked of a cluster (0: the partition's limit)
};

struct Completion {
  /// instance of a wait that ended with nothing finished: a signal cut it short (the runner then
  /// checks whether it was asked to stop) or its time was up (the runner shows its progress)
  static constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::size_t instance = 0;
  int exit_code = -1;  ///< -1: killed by a signal
  double wall_s = 0;
  /// How the job ended where its executor knows more than the exit code (a Slurm job's state:
  /// "TIMEOUT", "CANCELLED", "OUT_OF_MEMORY", ...); empty otherwise.
  std::string ended_as;
};

/// Where jobs run. The graph and the cache know only this interface, so a cluster executor
/// (SlurmExecutor, slurm_executor.hpp) plugs in beside the local one without touching them.
class Executor {
 public:
  virtual ~Executor() = default;
  [[nodiscard]] virtual std::size_t slots() const = 0;
  [[nodiscard]] virtual std::size_t running() const = 0;
  virtual void start(const Job& job) = 0;
  /// Blocks until one started job ends, or `at_most` has passed (then Completion::none); only call
  /// while running() > 0.
  virtual Completion wait_any(std::chrono::duration<double> at_most) = 0;
  /// Stops every running job (on interruption) and returns the completions it collected: those
  /// of jobs that had ended unnoticed (a signal cut the wait short) carry their own exit status,
  /// so a job that finished as the run was stopped is not lost.
  virtual std::vector<Completion> terminate_all() = 0;
  /// Cache key -> work directory of jobs an earlier run submitted that are still queued or
  /// running, or that ended while no runner watched (a runner killed with SIGKILL). A run asks
  /// once, before it starts anything, and keeps those directories. Local processes die with their
  /// runner: none.
  virtual std::map<std::string, std::filesystem::path> adoptable() { return {}; }
  /// Just before it starts the job of `key`: the work directory of the earlier run's job that a
  /// start() will adopt instead of starting another, if it is still there to adopt.
  virtual std::optional<std::filesystem::path> adoptable_workdir(const std::string& /*key*/) { return std::nullopt; }
};

/// Runs jobs as child processes of this one, at most `slots` at a time.
class LocalExecutor final : public Executor {
 public:
  explicit LocalExecutor(std::size_t slots) : slots_(slots) {}
  [[nodiscard]] std::size_t slots() const override { return slots_; }
  [[nodiscard]] std::size_t running() const override { return children_.size(); }
  void start(const Job& job) override;
  Completion wait_any(std::chrono::duration<double> at_most) override;
  std::vector<Completion> terminate_all() override;

 private:
  struct Child {
    std::size_t instance;
    std::chrono::steady_clock::time_point started;
  };
  static Completion completion(const Child& child, int status);
  std::size_t slots_;
  std::map<int, Child> children_;  // pid -> job
};

}  // namespace tidepile::workflow
