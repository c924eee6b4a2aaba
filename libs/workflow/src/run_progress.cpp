#include "tidepile/workflow/run_progress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>

namespace tidepile::workflow {

double RunningStage::remaining_s() const {
  if (latest && std::isfinite(latest->eta_s)) return std::max(0.0, latest->eta_s - latest_age_s);
  if (std::isfinite(expected_s) && elapsed_s < expected_s) return expected_s - elapsed_s;
  return NAN;
}

bool RunSnapshot::complete() const {
  return waiting_unknown == 0 && std::all_of(running.begin(), running.end(),
                                             [](const RunningStage& r) { return std::isfinite(r.remaining_s()); });
}

double RunSnapshot::eta_s() const {
  double longest_s = 0, work_s = waiting_s;
  for (const auto& r : running) {
    const double left_s = r.remaining_s();
    if (!std::isfinite(left_s)) continue;
    longest_s = std::max(longest_s, left_s);
    work_s += left_s;
  }
  return std::max(longest_s, work_s / static_cast<double>(std::max<std::size_t>(1, slots)));
}

std::string RunSnapshot::eta_text() const {
  const double eta = eta_s();
  if (complete()) return fmt::format("ETA {}", format_duration(eta));
  return eta > 0 ? fmt::format("ETA >= {}", format_duration(eta)) : std::string("ETA ?");
}

std::string RunSnapshot::summary() const {
  std::string text;
  for (const auto& r : running) {
    if (!r.latest) {
      text += fmt::format("{} {} | ", r.label, format_duration(r.elapsed_s));
    } else {
      text += fmt::format("{} {:.0f}% ({:.4g} of {:.4g} s simulated)", r.label, r.latest->percent,
                          r.latest->simulated_s, r.latest->total_s);
      text += std::isfinite(r.latest->eta_s) ? fmt::format(" ETA {} | ", format_duration(r.remaining_s())) : " | ";
    }
  }
  if (waiting > 0) text += fmt::format("{} waiting | ", waiting);
  return text + fmt::format("wall {}, {}", format_duration(elapsed_s), eta_text());
}

double seconds_since_written(const std::filesystem::path& file) {
  std::error_code ec;
  const auto written = std::filesystem::last_write_time(file, ec);
  if (ec) return 0;
  return std::max(0.0, std::chrono::duration<double>(std::filesystem::file_time_type::clock::now() - written).count());
}

std::optional<ProgressLine> latest_progress(const std::filesystem::path& log) {
  constexpr std::streamoff tail_bytes = 4096;  // several progress lines: one is always whole
  std::ifstream in(log, std::ios::binary | std::ios::ate);
  if (!in) return std::nullopt;
  const std::streamoff size = in.tellg();
  const std::streamoff from = std::max<std::streamoff>(0, size - tail_bytes);
  in.seekg(from);
  std::string tail(static_cast<std::size_t>(size - from), '\0');
  in.read(tail.data(), static_cast<std::streamsize>(tail.size()));
  for (std::size_t end = tail.size(); end > 0;) {
    const std::size_t start = tail.rfind('\n', end - 1);
    const std::size_t first = start == std::string::npos ? 0 : start + 1;
    if (auto line = parse_progress_line(std::string_view(tail).substr(first, end - first))) return line;
    if (start == std::string::npos) break;
    end = start;
  }
  return std::nullopt;
}

}  // namespace tidepile::workflow
