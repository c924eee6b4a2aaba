#pragma once
#include <chrono>
#include <string>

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
  [[nodiscard]] double elapsed_s() const;

 private:
  void report(double sim_time_s);
  std::string task_;
  double total_;
  std::chrono::steady_clock::time_point start_, last_;
  std::chrono::duration<double> interval_;
};

/// "1h02m03s"-style text for a duration in seconds.
std::string format_duration(double seconds);

}  // namespace tidepile
