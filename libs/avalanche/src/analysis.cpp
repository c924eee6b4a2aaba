#include "tidepile/avalanche/analysis.hpp"

#include <fmt/format.h>

#include "tidepile/core/error.hpp"

namespace tidepile::avalanche {

namespace {

/// Index of the first value at or after `start`, in a sorted vector (its size when none).
Eigen::Index first_at_or_after(const VecX& sorted, double start) {
  return std::lower_bound(sorted.data(), sorted.data() + sorted.size(), start) - sorted.data();
}

void require_window(const LocalRun& run, const std::string& source_name) {
  const Eigen::Index samples = run.series.time_s.size() - first_at_or_after(run.series.time_s, run.window_start_s);
  if (samples < 3)
    throw InputError(InputProblem{source_name, "/series/time", fmt::format("{} samples after the hold", samples),
                                  "at least 3 energy samples in the window"});
  const Eigen::Index snapshots =
      run.snapshots.time_s.size() - first_at_or_after(run.snapshots.time_s, run.window_start_s);
  if (snapshots < 2)
    throw InputError(InputProblem{source_name, "/snapshots", fmt::format("{} snapshots after the hold", snapshots),
                                  "at least 2 (the window's start and end)"});
}

double mean_free_radius_m(const Grains& g) {
  double sum = 0;
  for (Eigen::Index i = 0; i < g.size(); ++i)
    if (!g.fixed(i)) sum += g.radius_m(i);
  return sum / static_cast<double>(std::max<Eigen::Index>(1, g.free_count()));
}

EventReport report_event(const Event& e, const Series& window, const LocalRun& run, Eigen::Index first_snapshot,
                         const Settings& s) {
  EventReport r;
  r.samples = e;
  r.peak_time_s = window.time_s(e.peak);
  r.peak_forcing_time_s = window.forcing_time_s(e.peak);
  r.planet_distance_m = window.planet_distance_m(e.peak);
  r.start_time_s = window.time_s(e.first);
  r.end_time_s = window.time_s(e.last);
  const VecX in_window = run.snapshots.time_s.tail(run.snapshots.time_s.size() - first_snapshot);
  r.snapshots = bracket(in_window, r.start_time_s, r.end_time_s);
  r.snapshots.before += first_snapshot, r.snapshots.after += first_snapshot;
  r.motion =
      motion_between(run.snapshots.position_m[static_cast<std::size_t>(r.snapshots.before)],
                     run.snapshots.position_m[static_cast<std::size_t>(r.snapshots.after)], run.grains, s.motion);
  return r;
}

void add_shapes(const MatN3& before, const MatN3& after, const Grains& g, const Settings& s, Analysis& a) {
  a.before = pile_shape(before, g, s.slope_fit_band);
  a.after = pile_shape(after, g, s.slope_fit_band);
  a.bins = radial_bins(before, after, g, a.before.axis_x_m, a.before.axis_y_m,
                       s.profile_bin_width_over_radius * mean_free_radius_m(g));
  a.height_before_m = height_profile_m(before, g, a.bins, floor_top_m(before, g));
  a.height_after_m = height_profile_m(after, g, a.bins, floor_top_m(after, g));
}

}  // namespace

Series Series::from(double start_s) const {
  const Eigen::Index n = time_s.size() - first_at_or_after(time_s, start_s);
  const VecX slope = site_slope_rad.size() == time_s.size() ? VecX(site_slope_rad.tail(n)) : VecX();
  return {time_s.tail(n), forcing_time_s.tail(n), kinetic_J.tail(n), planet_distance_m.tail(n), slope};
}

VecX reference_level_J(const LocalRun& run, const LocalRun& reference, double half_width_s,
                       const std::string& source_name) {
  require_window(reference, source_name);
  const Series window = run.series.from(run.window_start_s);
  const Series other = reference.series.from(reference.window_start_s);
  if (other.time_s.size() != window.time_s.size() || !other.time_s.isApprox(window.time_s, 1e-12))
    throw InputError(InputProblem{source_name, "/series/time",
                                  fmt::format("{} samples from {} s", other.time_s.size(), other.time_s(0)),
                                  fmt::format("the local run's {} samples from {} s (the same schedule)",
                                              window.time_s.size(), window.time_s(0))});
  VecX level(window.time_s.size());
  Eigen::Index lo = 0, hi = 0;
  for (Eigen::Index i = 0; i < level.size(); ++i) {
    while (other.time_s(lo) < window.time_s(i) - half_width_s) ++lo;
    while (hi + 1 < other.time_s.size() && other.time_s(hi + 1) <= window.time_s(i) + half_width_s) ++hi;
    level(i) = other.kinetic_J.segment(lo, hi - lo + 1).maxCoeff();
  }
  return level;
}

Analysis analyse(const LocalRun& run, const Settings& s, const std::optional<Reference>& reference,
                 const std::string& source_name) {
  require_window(run, source_name);
  if (run.grains.free_count() == 0)
    throw InputError(InputProblem{source_name, "/grains/fixed", "only floor spheres", "at least one free grain"});
  const Series window = run.series.from(run.window_start_s);
  Analysis a;
  a.baseline_source = reference ? "reference" : "robust";
  a.baseline_J = robust_baseline_J(window.kinetic_J, s.mad_factor);
  a.level_J = VecX::Constant(window.kinetic_J.size(), a.baseline_J);
  if (reference) a.level_J = a.level_J.cwiseMax(reference->level_J);
  if (run.noise_floor_J && s.noise_floor_factor > 0) {
    a.level_J = a.level_J.cwiseMax(s.noise_floor_factor * *run.noise_floor_J);
    a.baseline_source += "+noise_floor";
  }
  Eigen::Index peak = 0;
  a.peak_J = window.kinetic_J.maxCoeff(&peak);
  a.peak_forcing_time_s = window.forcing_time_s(peak);
  a.peak_planet_distance_m = window.planet_distance_m(peak);
  const Eigen::Index first_snapshot = first_at_or_after(run.snapshots.time_s, run.window_start_s);
  for (const Event& e : find_events(window.kinetic_J, a.level_J, s.events))
    a.events.push_back(report_event(e, window, run, first_snapshot, s));
  a.encounter_snapshots = {first_snapshot, run.snapshots.time_s.size() - 1};
  const MatN3& before = run.snapshots.position_m[static_cast<std::size_t>(a.encounter_snapshots.before)];
  const MatN3& after = run.snapshots.position_m.back();
  a.encounter = motion_between(before, after, run.grains, s.motion);
  a.free_grains = run.grains.free_count();
  add_shapes(before, after, run.grains, s, a);
  a.max_site_slope_change_rad = max_slope_change_rad(window.site_slope_rad);
  if (run.pile_mu_s) a.safety = safety_check(*run.pile_mu_s, a.before.slope_angle_rad, window.site_slope_rad);
  a.planet_azimuth_at_perigee_rad = run.planet_azimuth_at_perigee_rad;
  if (!reference) {
    a.outcome = classify(a.encounter.count(), a.free_grains, a.after.slope_angle_rad - a.before.slope_angle_rad,
                         s.classification);
    return a;
  }
  a.against_reference = motion_between(reference->final_position_m, after, run.grains, s.motion);
  a.reference_after = pile_shape(reference->final_position_m, run.grains, s.slope_fit_band);
  a.outcome = classify(a.against_reference->count(), a.free_grains,
                       a.after.slope_angle_rad - a.reference_after->slope_angle_rad, s.classification);
  return a;
}

}  // namespace tidepile::avalanche
