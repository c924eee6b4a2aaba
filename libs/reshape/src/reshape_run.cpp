#include "tidepile/reshape/reshape_run.hpp"

#include <algorithm>
#include <cmath>

#include "tidepile/core/constants.hpp"
#include "tidepile/dem/timestep.hpp"
#include "tidepile/reshape/diagnostics.hpp"

namespace tidepile::reshape {

namespace {

dem::GrainScale grain_scale(const dem::Material& material, const dem::Particles& p, double equivalent_radius_m,
                            double semi_major_axis_m, double spin_rate_rad_s, double samples, double g_const) {
  double mass = 0, sphere_volume = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    mass += p.mass_kg[i], sphere_volume += 4.0 / 3.0 * pi * std::pow(p.radius_m[i], 3);
  const double body_volume = 4.0 / 3.0 * pi * std::pow(equivalent_radius_m, 3);
  const auto [lo, hi] = std::minmax_element(p.radius_m.begin(), p.radius_m.end());
  dem::GrainScale s;
  s.material = material;
  s.radius_min_m = *lo, s.radius_max_m = *hi;
  s.density_kg_m3 = mass / sphere_volume;
  s.gravity_m_s2 = g_const * mass / (equivalent_radius_m * equivalent_radius_m);  // Newton, surface of R_eq
  s.impact_speed_m_s = spin_rate_rad_s * semi_major_axis_m;
  s.pile_height_m = equivalent_radius_m;
  s.packing_fraction = sphere_volume / body_volume;
  s.samples_per_contact = samples;
  return s;
}

Sample sample_now(const dem::Simulation& sim, double time_s, double planet_distance_m) {
  const PileState s = pile_state(sim.particles());
  return {time_s,
          planet_distance_m,
          s.shape_factor,
          s.principal_moments_kg_m2,
          s.omega_rad_s,
          s.angular_momentum_kg_m2_s,
          s.kinetic_J,
          s.internal_kinetic_J,
          sim.energies().balance(),
          max_overlap_fraction(sim.particles())};
}

std::int64_t steps_for(double duration_s, double dt_s) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(duration_s / dt_s)));
}

}  // namespace

ContactChoice choose_contacts(const dem::Material& base, const dem::Particles& boulders, double equivalent_radius_m,
                              double semi_major_axis_m, double spin_rate_rad_s, double overlap_target,
                              double samples_per_contact, double g_m3_kg_s2) {
  dem::GrainScale scale = grain_scale(base, boulders, equivalent_radius_m, semi_major_axis_m, spin_rate_rad_s,
                                      samples_per_contact, g_m3_kg_s2);
  ContactChoice c;
  // The static overlap is ∝ 1/k_n (SRM12 eq. 5): one factor brings it to the target.
  c.stiffness_scale = dem::analyse_contacts(scale).overlap_static / overlap_target;
  c.material = base;
  c.material.k_n_kg_s2 *= c.stiffness_scale, c.material.k_t_kg_s2 *= c.stiffness_scale;
  scale.material = c.material;
  const dem::ContactReport report = dem::analyse_contacts(scale);
  c.overlap_target = overlap_target;
  c.overlap_static_estimate = report.overlap_static;
  c.overlap_spin_estimate = report.overlap_impact;
  c.surface_gravity_m_s2 = scale.gravity_m_s2;
  c.contact_duration_s = report.contact_duration_s;
  c.dt_s = report.dt_recommended_s;
  return c;
}

void spin_up(dem::Particles& boulders, const Vec3& omega_rad_s) {
  const Vec3 centre = pile_state(boulders).centre_m;
  for (std::size_t i = 0; i < boulders.size(); ++i) {
    boulders.velocity_m_s[i] = omega_rad_s.cross(boulders.position_m[i] - centre);
    boulders.spin_rad_s[i] = omega_rad_s;
  }
}

SettleResult settle(dem::Simulation& sim, const SettleConfig& config, const ProgressFn& progress) {
  const double dt = sim.config().dt_s;
  const std::int64_t chunk = steps_for(config.check_interval_s, dt);
  const std::int64_t first = sim.step_count(), max_steps = steps_for(config.max_s, dt);
  const double t0 = sim.time_s();
  SettleResult r;
  r.samples.push_back(sample_now(sim, sim.time_s(), 0));
  const Vec3 l0 = r.samples.front().angular_momentum_kg_m2_s;
  int steady = 0;
  while (sim.step_count() - first < max_steps) {
    sim.step(std::min(chunk, max_steps - (sim.step_count() - first)));
    r.samples.push_back(sample_now(sim, sim.time_s(), 0));
    const Sample& now = r.samples.back();
    const double prev = r.samples[r.samples.size() - 2].shape_factor;
    r.angular_momentum_drift_relative =
        std::max(r.angular_momentum_drift_relative, (now.angular_momentum_kg_m2_s - l0).norm() / l0.norm());
    steady = std::abs(now.shape_factor - prev) <= config.tolerance * std::abs(prev) ? steady + 1 : 0;
    if (progress) progress(sim.time_s() - t0);
    if (steady >= config.steady_checks && sim.time_s() - t0 >= config.min_s) {
      r.steady = true;
      break;
    }
  }
  const std::size_t window =
      std::min<std::size_t>(r.samples.size(), static_cast<std::size_t>(config.steady_checks) + 1);
  double lo = 1e300, hi = -1e300, mean = 0;
  for (std::size_t k = r.samples.size() - window; k < r.samples.size(); ++k) {
    const double s = r.samples[k].shape_factor;
    lo = std::min(lo, s), hi = std::max(hi, s), mean += s / static_cast<double>(window);
  }
  r.sigma_scatter = (hi - lo) / mean;
  return r;
}

double internal_energy_ratio(const Sample& s) {
  return s.internal_kinetic_J / (0.5 * s.angular_momentum_kg_m2_s.dot(s.omega_rad_s));
}

namespace {

/// The rigid motion of the pile now, particle by particle: V + ω × (r − R) and ω.
void damp_towards_rigid_rotation(dem::Simulation& sim, double factor) {
  const dem::Particles& p = sim.particles();
  const PileState state = pile_state(p);
  std::vector<Vec3> velocity(p.size()), spin(p.size(), state.omega_rad_s);
  for (std::size_t i = 0; i < p.size(); ++i)
    velocity[i] = state.centre_velocity_m_s + state.omega_rad_s.cross(p.position_m[i] - state.centre_m);
  sim.damp_motion_about(factor, velocity, spin);
}

}  // namespace

QuietResult settle_quietly(dem::Simulation& sim, const QuietConfig& config, const ProgressFn& progress) {
  const double dt = sim.config().dt_s;
  const std::int64_t check = steps_for(config.check_interval_s, dt), first = sim.step_count();
  const std::int64_t max_steps = steps_for(config.max_s, dt);
  const double factor = std::exp(-config.damping_steps * dt / config.damping_time_s);
  const double t0 = sim.time_s();
  QuietResult r;
  r.samples.push_back(sample_now(sim, t0, 0));
  const Vec3 l0 = r.samples.front().angular_momentum_kg_m2_s;
  bool damping = internal_energy_ratio(r.samples.back()) >= config.energy_ratio;
  while (sim.step_count() - first < max_steps) {
    const std::int64_t chunk = std::min(check, max_steps - (sim.step_count() - first));
    if (damping) {
      for (std::int64_t done = 0; done < chunk; done += config.damping_steps) {
        sim.step(std::min<std::int64_t>(config.damping_steps, chunk - done));
        damp_towards_rigid_rotation(sim, factor);
      }
      r.damped_s += static_cast<double>(chunk) * dt;
    } else {
      sim.step(chunk);
      r.held_s += static_cast<double>(chunk) * dt;
    }
    r.samples.push_back(sample_now(sim, sim.time_s(), 0));
    const Sample& now = r.samples.back();
    r.angular_momentum_drift_relative =
        std::max(r.angular_momentum_drift_relative, (now.angular_momentum_kg_m2_s - l0).norm() / l0.norm());
    r.energy_ratio = internal_energy_ratio(now);
    if (progress) progress(sim.time_s() - t0);
    damping = r.energy_ratio >= config.energy_ratio;
    if (damping) r.held_s = 0;
    if (r.held_s >= config.hold_s) {
      r.settled = true;
      break;
    }
  }
  return r;
}

EncounterResult encounter(dem::Simulation& sim, PlanetTide& tide, const EncounterConfig& config,
                          const ProgressFn& progress) {
  const double dt = sim.config().dt_s;
  const TideClock clock{sim.time_s(), config.orbit_start_s, config.sim_to_spc};
  if (config.tide) tide.arm(clock);
  const std::int64_t first = sim.step_count();
  const std::int64_t total = steps_for(config.orbit_end_s - config.orbit_start_s, dt);
  const std::int64_t chunk = steps_for(config.sample_interval_s, dt);
  EncounterResult r;
  r.start_position_m = sim.particles().position_m;
  const auto record = [&] {
    const double distance = tide.distance_m(clock.orbit_time_s(sim.time_s()));
    r.samples.push_back(sample_now(sim, clock.orbit_time_s(sim.time_s()), distance));
  };
  record();
  while (sim.step_count() - first < total) {
    sim.step(std::min(chunk, total - (sim.step_count() - first)));
    record();
    if (progress) progress(sim.time_s() - clock.sim_start_s);
  }
  return r;
}

double max_relative_sigma_change(const std::vector<Sample>& samples) {
  double worst = 0;
  for (const Sample& s : samples)
    worst = std::max(worst, std::abs(s.shape_factor - samples.front().shape_factor) / samples.front().shape_factor);
  return worst;
}

double fluid_roche_limit_planet_radii(double planet_density_kg_m3, double bulk_density_kg_m3) {
  return 2.44 * std::cbrt(planet_density_kg_m3 / bulk_density_kg_m3);  // Roche (1849), fluid, circular orbit
}

}  // namespace tidepile::reshape
