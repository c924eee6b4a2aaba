#pragma once
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

namespace tidepile {

/// Progress of a long loop, logged at info level at most every `interval`:
/// percent done, simulated time, wall time spent and ETA from the mean rate so far.
class Progress {
 public:
  Progress(std::string task, double total_sim_time_s, std::chrono::duration<double> interval = std::chrono::seconds(5));
  /// Cheap when nothing is due: one clock read.
  void update(double sim_time_s);
  /// Logs the final line (always).
  void finish(double sim_time_s);
  /// A run resumed at sim_time_s after earlier segments took earlier_wall_s: elapsed_s() counts
  /// them, and the ETA comes from this segment's pace alone (the earlier ones may have run on
  /// other threads or a busier machine).
  void resume(double earlier_wall_s, double sim_time_s);
  /// Wall time since the start, earlier segments of a resumed run included.
  [[nodiscard]] double elapsed_s() const;
  /// Wall time still needed to reach the total at this segment's pace; NaN until it has advanced.
  [[nodiscard]] double eta_s(double sim_time_s) const;

 private:
  void report(double sim_time_s);
  std::string task_;
  double total_;
  double earlier_wall_s_ = 0, resumed_at_sim_s_ = 0;
  std::chrono::steady_clock::time_point start_, last_;
  std::chrono::duration<double> interval_;
};

/// "1h02m03s"-style text for a duration in seconds.
std::string format_duration(double seconds);
/// Now, as "2026-12-23 21:45 UTC" (the date of a report or a run index).
std::string utc_now_text();
/// The seconds of format_duration's text; nullopt for any other text (e.g. "?").
std::optional<double> parse_duration(std::string_view text);

/// One line of Progress, as it writes it and as the runner reads it back from a stage's log.
struct ProgressLine {
  std::string task;
  double percent = 0, simulated_s = 0, total_s = 0, wall_s = 0;
  double eta_s = NAN;  ///< NaN: not known yet ("ETA ?")
};
std::string format_progress_line(const ProgressLine& line);
/// The line format_progress_line wrote, with or without a log prefix such as "[info] ";
/// nullopt for any other line.
std::optional<ProgressLine> parse_progress_line(std::string_view text);

}  // namespace tidepile
