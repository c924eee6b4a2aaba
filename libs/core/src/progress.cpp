#include "tidepile/core/progress.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <ctime>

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
  spdlog::info("{}",
               format_progress_line({task_, 100.0 * fraction, sim_time_s, total_, elapsed_s(), eta_s(sim_time_s)}));
}

std::string format_progress_line(const ProgressLine& l) {
  return fmt::format("{}: {:5.1f}%  simulated {:.4g} of {:.4g} s  wall {}  ETA {}", l.task, l.percent, l.simulated_s,
                     l.total_s, format_duration(l.wall_s),
                     std::isfinite(l.eta_s) ? format_duration(l.eta_s) : std::string("?"));
}

std::optional<ProgressLine> parse_progress_line(std::string_view text) {
  constexpr std::string_view marker = "%  simulated ";
  const auto at = text.find(marker);
  if (at == std::string_view::npos) return std::nullopt;
  auto colon = text.rfind(": ", at);  // "TASK: " then the right-aligned percent
  if (colon == std::string_view::npos) return std::nullopt;
  std::string_view task = text.substr(0, colon);
  if (task.size() > 2 && task.front() == '[')  // a log prefix: "[info] "
    if (const auto close = task.find("] "); close != std::string_view::npos) task.remove_prefix(close + 2);
  ProgressLine l;
  l.task = std::string(task);
  char wall[32] = {}, eta[32] = {};
  const std::string rest(text.substr(colon + 1));
  if (std::sscanf(rest.c_str(), "%lf%%  simulated %lf of %lf s  wall %31s  ETA %31s", &l.percent, &l.simulated_s,
                  &l.total_s, wall, eta) != 5)
    return std::nullopt;
  const auto wall_s = parse_duration(wall);
  if (!wall_s) return std::nullopt;
  l.wall_s = *wall_s;
  l.eta_s = parse_duration(eta).value_or(NAN);
  return l;
}

std::string utc_now_text() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", &utc);
  return text;
}

std::optional<double> parse_duration(std::string_view text) {
  double seconds = 0;
  bool any = false;
  long value = -1;
  for (const char c : text) {
    if (c >= '0' && c <= '9') {
      value = (value < 0 ? 0 : value * 10) + (c - '0');
      continue;
    }
    const double unit = c == 'h' ? 3600 : c == 'm' ? 60 : c == 's' ? 1 : 0;
    if (unit == 0 || value < 0) return std::nullopt;
    seconds += unit * static_cast<double>(value);
    value = -1;
    any = true;
  }
  if (!any || value >= 0) return std::nullopt;
  return seconds;
}

std::string format_duration(double seconds) {
  const long total = std::lround(std::max(0.0, seconds));
  const long h = total / 3600, m = (total % 3600) / 60, s = total % 60;
  if (h > 0) return fmt::format("{}h{:02d}m{:02d}s", h, m, s);
  if (m > 0) return fmt::format("{}m{:02d}s", m, s);
  return fmt::format("{}s", s);
}

}  // namespace tidepile
