#include "tidepile/local/local_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "quiescence.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/progress.hpp"

namespace tidepile::local {

namespace {

/// Time at which distance crosses `level` between samples k and k+1 (linear).
double crossing(const VecX& t, const VecX& d, Eigen::Index k, double level) {
  const double w = (level - d(k)) / (d(k + 1) - d(k));
  return t(k) + w * (t(k + 1) - t(k));
}

std::int64_t steps_for(double seconds, double dt_s) { return std::llround(seconds / dt_s); }

EnergySample sample(const dem::Simulation& sim, const frames::ForcingClock& clock,
                    const frames::SiteInterpolant& forcing) {
  const dem::Energies e = sim.energies();
  const auto& p = sim.particles();
  double vmax = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) vmax = std::max(vmax, p.velocity_m_s[i].norm());
  const double tf = clock.forcing_time(sim.time_s());
  return {sim.time_s(), tf, e.kinetic_translational_J, e.kinetic_rotational_J, vmax, forcing.at(tf).planet.norm(),
          e.balance()};
}

Snapshot snapshot(const dem::Simulation& sim, const frames::ForcingClock& clock) {
  const auto& p = sim.particles();
  return {sim.step_count(), sim.time_s(), clock.forcing_time(sim.time_s()), to_rows(p.position_m),
          to_rows(p.velocity_m_s)};
}

}  // namespace

Window window_from_distances(const VecX& t, const VecX& d, double start_m, double end_m) {
  const Eigen::Index n = t.size();
  Eigen::Index peri = 0;
  d.minCoeff(&peri);
  Window w{t(0), t(n - 1)};
  if (start_m > d(0) * (1 + 1e-9))
    throw InputError(InputProblem{"forcing", "start_distance", fmt::format("{:.6g} m", start_m),
                                  fmt::format("at most {:.6g} m, where the forcing record starts", d(0))});
  if (end_m > d(n - 1) * (1 + 1e-9))
    throw InputError(InputProblem{"forcing", "end_distance", fmt::format("{:.6g} m", end_m),
                                  fmt::format("at most {:.6g} m, where the forcing record ends", d(n - 1))});
  // a distance the pass never comes down to has no crossing (the window would run backwards)
  const auto require_reached = [&](const char* key, double distance_m) {
    if (distance_m < d(peri) * (1 - 1e-9))
      throw InputError(
          InputProblem{"forcing", key, fmt::format("{:.6g} m", distance_m),
                       fmt::format("at least {:.6g} m, the closest approach in the forcing record", d(peri))});
  };
  require_reached("start_distance", start_m);
  require_reached("end_distance", end_m);
  for (Eigen::Index k = peri; k > 0; --k)
    if (d(k - 1) >= start_m) {
      w.start_s = crossing(t, d, k - 1, start_m);
      break;
    }
  for (Eigen::Index k = peri; k + 1 < n; ++k)
    if (d(k + 1) >= end_m) {
      w.end_s = crossing(t, d, k, end_m);
      break;
    }
  return w;
}

Schedule make_schedule(double dt_s, double duration_s, double energy_interval_s, double interval_s,
                       double dense_interval_s, double dense_centre_s, double dense_half_width_s,
                       const frames::ForcingClock& clock) {
  // Sizes checked before anything is allocated: a hold or window of 1e15 s used to grow the
  // schedule until the machine ran out of memory.
  const double snapshots = duration_s / interval_s + 2 * dense_half_width_s / dense_interval_s + 3;
  const double samples = duration_s / std::max(energy_interval_s, dt_s);
  if (!(duration_s / dt_s <= max_steps) || !(snapshots <= max_snapshots) || !(samples <= max_energy_samples))
    throw InputError(InputProblem{
        "parameters", "hold, start_distance, end_distance",
        fmt::format("a run of {:.3g} s: {:.3g} steps, {:.3g} snapshots, {:.3g} energy samples", duration_s,
                    duration_s / dt_s, snapshots, samples),
        fmt::format("at most {:.0e} steps, {:.0e} snapshots and {:.0e} samples (or longer snapshot and energy "
                    "intervals)",
                    max_steps, max_snapshots, max_energy_samples)});
  Schedule s;
  s.dt_s = dt_s;
  s.total_steps = steps_for(duration_s, dt_s);
  s.energy_every_steps = std::max<std::int64_t>(1, steps_for(energy_interval_s, dt_s));
  std::vector<std::int64_t>& snaps = s.snapshot_steps;
  snaps = {0, steps_for(clock.hold_s, dt_s), s.total_steps};
  for (double t = 0; t < duration_s; t += interval_s) snaps.push_back(steps_for(t, dt_s));
  // Dense snapshots: simulation times whose forcing time lies within the dense window.
  const double dense_start = clock.hold_s + (dense_centre_s - dense_half_width_s - clock.start_s);
  for (double t = std::max(clock.hold_s, dense_start); t <= dense_start + 2 * dense_half_width_s && t <= duration_s;
       t += dense_interval_s)
    snaps.push_back(steps_for(t, dt_s));
  std::sort(snaps.begin(), snaps.end());
  snaps.erase(std::unique(snaps.begin(), snaps.end()), snaps.end());
  while (!snaps.empty() && snaps.back() > s.total_steps) snaps.pop_back();
  return s;
}

void run(dem::Simulation& sim, const Schedule& schedule, const frames::ForcingClock& clock,
         const frames::SiteInterpolant& forcing, Record& record, double checkpoint_interval_s,
         const std::function<void(const Record&)>& checkpoint, double earlier_wall_s, const Quiescence& quiescence) {
  Progress progress("tidepile-local", static_cast<double>(schedule.total_steps) * schedule.dt_s);
  if (sim.step_count() > 0) progress.resume(earlier_wall_s, sim.time_s());
  auto last_checkpoint = std::chrono::steady_clock::now();
  auto next_snapshot =
      std::lower_bound(schedule.snapshot_steps.begin(), schedule.snapshot_steps.end(), sim.step_count());
  // A resumed run has already recorded the snapshot at its checkpoint step.
  while (next_snapshot != schedule.snapshot_steps.end() && !record.snapshots.empty() &&
         *next_snapshot <= record.snapshots.back().step)
    ++next_snapshot;
  for (;;) {
    const std::int64_t now = sim.step_count();
    if (now % schedule.energy_every_steps == 0 || now == schedule.total_steps)
      if (record.energy.empty() || record.energy.back().time_s < sim.time_s())
        record.energy.push_back(sample(sim, clock, forcing));
    if (next_snapshot != schedule.snapshot_steps.end() && *next_snapshot == now) {
      record.snapshots.push_back(snapshot(sim, clock));
      ++next_snapshot;
    }
    progress.update(sim.time_s());
    if (now >= schedule.total_steps) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >=
        checkpoint_interval_s) {
      checkpoint(record);
      last_checkpoint = std::chrono::steady_clock::now();
    }
    std::int64_t next =
        std::min(schedule.total_steps, (now / schedule.energy_every_steps + 1) * schedule.energy_every_steps);
    if (next_snapshot != schedule.snapshot_steps.end()) next = std::min(next, *next_snapshot);
    detail::advance_quiescent(sim, next, quiescence, record.sleep, clock, forcing);
  }
  progress.finish(sim.time_s());
}

Displacement displacement(const MatN3& before, const MatN3& after, const dem::Particles& grains) {
  Displacement d;
  for (Eigen::Index i = 0; i < before.rows(); ++i) {
    if (grains.fixed[static_cast<std::size_t>(i)]) continue;
    const double moved = (after.row(i) - before.row(i)).norm();
    const double radius = grains.radius_m[static_cast<std::size_t>(i)];
    d.max_m = std::max(d.max_m, moved);
    d.max_over_radius = std::max(d.max_over_radius, moved / radius);
    if (moved > 0.1 * radius) ++d.grains_beyond_tenth_radius;
  }
  return d;
}

}  // namespace tidepile::local
