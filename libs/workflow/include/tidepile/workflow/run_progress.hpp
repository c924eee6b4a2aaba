#pragma once
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tidepile/core/progress.hpp"

namespace tidepile::workflow {

/// A running stage as the runner sees it between waits (issue 30: live progress).
struct RunningStage {
  std::string label;
  std::filesystem::path log;
  double elapsed_s = 0;
  double expected_s = NAN;             ///< its recorded run time, where the store has one
  std::optional<ProgressLine> latest;  ///< the last progress line in its log
  double latest_age_s = 0;             ///< since that line was written (the log's last change)
  /// The stage's own ETA less the time since it said so; else its expected time less what has
  /// passed; NaN when neither is known (or the expected time has passed: it was wrong).
  [[nodiscard]] double remaining_s() const;
};

/// Where a run stands: what runs, what waits, and what that will cost.
struct RunSnapshot {
  std::vector<RunningStage> running;
  std::size_t waiting = 0;
  std::size_t waiting_unknown = 0;  ///< waiting instances whose stage has no recorded run time
  double waiting_s = 0;             ///< recorded run time of the other waiting instances
  std::size_t slots = 1;
  double elapsed_s = 0;
  /// The run's ETA from the stages' own: the longest running stage's remaining time, or all the
  /// remaining stage time over the slots when that is longer. A lower bound when some stage has
  /// no estimate (`complete()` false).
  [[nodiscard]] double eta_s() const;
  [[nodiscard]] bool complete() const;
  /// "local 42% (1080 of 2558 s simulated) ETA 1m23s | flyby 3s | 2 waiting | wall 5m02s, ETA 3m10s"
  /// (">= 3m10s" when partial; a stage with no progress line yet shows how long it has run).
  [[nodiscard]] std::string summary() const;
  /// "ETA 3m10s", ">= 3m10s" or "?" when nothing is known.
  [[nodiscard]] std::string eta_text() const;
};

/// The last progress line a stage has logged so far (its log's tail only is read).
std::optional<ProgressLine> latest_progress(const std::filesystem::path& log);
/// Seconds since `file` last changed (0 when it cannot be told).
double seconds_since_written(const std::filesystem::path& file);

}  // namespace tidepile::workflow
