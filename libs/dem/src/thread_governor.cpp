#include "tidepile/dem/thread_governor.hpp"

#include <algorithm>

namespace tidepile::dem {

namespace {

/// Recent chunks count most: the machine's load changes.
void blend(double& mean, double value) { mean = mean == 0 || std::isnan(mean) ? value : 0.5 * (mean + value); }

}  // namespace

bool ThreadGovernor::probes_team() const {
  // from one thread, the team is tried only where the idle processors cannot tell, or to see
  // whether it is still slower on free cores
  return chosen_ == 1 && (team_slower_ || std::isnan(idle_cpus_));
}

ThreadGovernor::Chunk ThreadGovernor::next(std::int64_t remaining) const {
  const auto steps = std::clamp<std::int64_t>(std::llround(steps_per_chunk_), 1, std::max<std::int64_t>(remaining, 1));
  if (full_team_ <= 1) return {1, remaining};
  if (chunks_since_probe_ < probe_interval_) return {chosen_, steps};
  if (chosen_ != 1) return {1, std::max<std::int64_t>(1, steps / 4)};  // is one thread faster?
  if (!probes_team()) return {1, steps};
  const std::int64_t probe = std::max<std::int64_t>(2, steps / 16);  // short: a slow team costs little
  return remaining > probe ? Chunk{full_team_, probe, 1} : Chunk{1, steps};
}

void ThreadGovernor::back_off() { probe_interval_ = std::min(2 * probe_interval_, max_probe_interval); }

void ThreadGovernor::choose(int team) {
  if (team != chosen_) {
    chosen_ = team;
    probe_interval_ = first_probe_after;
  } else {
    back_off();
  }
  chunks_since_probe_ = 0;
}

void ThreadGovernor::record_team(double per_step, bool shared) {
  if (!shared) return blend(team_s_per_step_, per_step);
  chosen_ = 1;  // a team mate was off its core: it will be again
  team_slower_ = false;
  idle_cpus_ = NAN;  // measured afresh on one thread
  chunks_since_probe_ = 0;
  back_off();  // a team that failed again is tried less often
}

void ThreadGovernor::record_one(double idle_cpus) {
  if (std::isnan(idle_cpus)) return;
  blend(idle_cpus_, idle_cpus);
  if (!team_slower_ && idle_cpus_ >= free_above * (full_team_ - 1)) {
    chosen_ = full_team_;
    chunks_since_probe_ = 0;
  }
}

void ThreadGovernor::record(const Chunk& chunk, double wall_s, double cpu_s, double idle_cpus) {
  if (full_team_ <= 1 || chunk.steps <= 0 || wall_s <= 0) return;
  const double per_step = wall_s / static_cast<double>(chunk.steps);
  const bool team = chunk.team != 1;
  const bool shared = spinning_waits_ && team && cpu_s / (wall_s * chunk.team) < shared_below;
  if (!team) blend(one_s_per_step_, per_step);
  if (chunk.team == chosen_) {
    steps_per_chunk_ = std::clamp(chunk_target_s / std::max(per_step, 1e-9), 1.0, 1e6);
    ++chunks_since_probe_;
    return team ? record_team(per_step, shared) : record_one(idle_cpus);
  }
  if (team) {  // a probe from one thread: are the cores free, and is the team faster on them?
    const bool faster = team_s_per_step_ == 0 || team_s_per_step_ < one_s_per_step_;
    if (!shared && faster) team_slower_ = false;
    return choose(!shared && faster ? full_team_ : 1);
  }
  // a probe from the team: is one thread faster on free cores (a small scene)?
  team_slower_ = team_s_per_step_ > 0 && one_s_per_step_ < team_s_per_step_;
  choose(team_slower_ ? 1 : full_team_);
}

}  // namespace tidepile::dem
