#include "tidepile/dem/thread_governor.hpp"

#include <algorithm>
#include <cmath>

namespace tidepile::dem {

ThreadGovernor::Chunk ThreadGovernor::next(std::int64_t remaining) const {
  const auto steps = std::clamp<std::int64_t>(std::llround(steps_per_chunk_), 1, std::max<std::int64_t>(remaining, 1));
  if (full_team_ <= 1) return {1, remaining};
  // a probe of the other team: a short chunk, so that a slow team costs little
  if (chunks_since_probe_ >= probe_interval_) return {other(), std::max<std::int64_t>(1, steps / 4)};
  return {chosen_, steps};
}

void ThreadGovernor::record(const Chunk& chunk, double seconds) {
  if (full_team_ <= 1 || chunk.steps <= 0) return;
  const double per_step = seconds / static_cast<double>(chunk.steps);
  double& cost = cost_s_per_step_[chunk.team == 1 ? 0 : 1];
  cost = cost == 0 ? per_step : 0.5 * (cost + per_step);  // the machine's load changes: recent chunks count most
  if (chunk.team == chosen_) {
    steps_per_chunk_ = std::clamp(chunk_target_s / std::max(per_step, 1e-9), 1.0, 1e6);
    ++chunks_since_probe_;
    return;
  }
  chunks_since_probe_ = 0;
  const double one = cost_s_per_step_[0], team = cost_s_per_step_[1];
  const int better = one > 0 && team > 0 && one < team ? 1 : full_team_;
  if (better != chosen_) {
    chosen_ = better;
    probe_interval_ = first_probe_after;
  } else {
    probe_interval_ = std::min(2 * probe_interval_, max_probe_interval);
  }
}

}  // namespace tidepile::dem
