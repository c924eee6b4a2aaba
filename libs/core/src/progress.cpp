#include "tidepile/core/progress.hpp"

#include <spdlog/spdlog.h>

#include <cmath>

namespace tidepile {

Progress::Progress(std::string task, double total_sim_time_s, std::chrono::duration<double> interval)
    : task_(std::move(task)),
      total_(total_sim_time_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_),
      interval_(interval) {}

void Progress::update(double sim_time_s) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < interval_) return;
  last_ = now;
  report(sim_time_s);
}

void Progress::finish(double sim_time_s) { report(sim_time_s); }

void Progress::resume(double earlier_wall_s, double sim_time_s) {
  earlier_wall_s_ = earlier_wall_s;
  resumed_at_sim_s_ = sim_time_s;
}

double Progress::elapsed_s() const {
  return earlier_wall_s_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::eta_s(double sim_time_s) const {
  const double done_s = std::min(sim_time_s, total_);
  if (total_ <= 0 || done_s >= total_) return 0;
  const double done_here_s = done_s - resumed_at_sim_s_;
  if (done_here_s <= 0) return NAN;
  return (elapsed_s() - earlier_wall_s_) * (total_ - done_s) / done_here_s;
}

void Progress::report(double sim_time_s) {
  const double fraction = total_ > 0 ? std::clamp(sim_time_s / total_, 0.0, 1.0) : 1.0;
  const double spent = elapsed_s();
  const double eta = eta_s(sim_time_s);
  spdlog::info("{}: {:5.1f}%  simulated {:.4g} of {:.4g} s  wall {}  ETA {}", task_, 100.0 * fraction, sim_time_s,
               total_, format_duration(spent), std::isfinite(eta) ? format_duration(eta) : std::string("?"));
}

std::string format_duration(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  const long h = total / 3600, m = (total % 3600) / 60, s = total % 60;
  if (h > 0) return fmt::format("{}h{:02d}m{:02d}s", h, m, s);
  if (m > 0) return fmt::format("{}m{:02d}s", m, s);
  return fmt::format("{}s", s);
}

}  // namespace tidepile
