#include "tidepile/dem/analytic_cases.hpp"

#include <algorithm>
#include <cmath>

#include "tidepile/core/constants.hpp"

namespace tidepile::dem {

namespace {
constexpr double initial_gap_m = 1e-4;
double sphere_mass(double radius_m, double density_kg_m3) {
  return density_kg_m3 * 4.0 / 3.0 * pi * radius_m * radius_m * radius_m;
}
SimulationConfig open_config(double dt_s) {
  SimulationConfig c;
  c.dt_s = dt_s;
  c.skin_m = 1e-3;
  return c;
}
}  // namespace

CollisionMeasure measure_collision(Simulation& sim, const std::function<double(const Particles&)>& gap_of,
                                   const std::function<double(const Particles&)>& separation_speed_of,
                                   double approach_m_s) {
  CollisionMeasure r;
  double previous_gap = gap_of(sim.particles());
  double start = -1;
  for (int k = 0; k < 1000000; ++k) {
    sim.step();
    const double gap = gap_of(sim.particles());
    const double t = sim.time_s();
    const double crossing = t - sim.config().dt_s * gap / (gap - previous_gap);  // time at which gap = 0
    if (start < 0 && gap < 0 && previous_gap >= 0) start = crossing;
    if (start >= 0 && gap >= 0 && previous_gap < 0) {
      r.duration_s = crossing - start;
      r.restitution = separation_speed_of(sim.particles()) / approach_m_s;
      r.completed = true;
      return r;
    }
    previous_gap = gap;
  }
  return r;
}

CollisionMeasure head_on_collision(const Material& m, double radius_m, double density_kg_m3, double approach_m_s,
                                   double dt_s) {
  const double mass = sphere_mass(radius_m, density_kg_m3);
  Particles p;
  p.add(1, Vec3(0, 0, 0), radius_m, mass, 0, false);
  p.add(2, Vec3(2 * radius_m + initial_gap_m, 0, 0), radius_m, mass, 0, false);
  p.velocity_m_s[0] = Vec3(approach_m_s / 2, 0, 0);
  p.velocity_m_s[1] = Vec3(-approach_m_s / 2, 0, 0);
  Simulation sim(std::move(p), {m}, open_config(dt_s));
  return measure_collision(
      sim, [&](const Particles& q) { return (q.position_m[1] - q.position_m[0]).norm() - 2 * radius_m; },
      [](const Particles& q) { return q.velocity_m_s[1].x() - q.velocity_m_s[0].x(); }, approach_m_s);
}

double oblique_elastic_energy_error(const Material& m, double radius_m, double density_kg_m3, double dt_s,
                                    double duration_s) {
  Material elastic = m;
  elastic.mu_s = elastic.mu_r = elastic.mu_t = 0;
  elastic.eps_n = elastic.eps_t = 1;
  double sum = 0;
  for (int phase = 0; phase < 8; ++phase) {
    Particles p;
    p.add(1, Vec3(0, 0, 0), radius_m, sphere_mass(radius_m, density_kg_m3), 0, false);
    const double shift = 0.02 * dt_s * phase / 8;  // relative speed 0.02 m/s along x
    p.add(2, Vec3(2.15 * radius_m + shift, 0.6 * radius_m, 0.2 * radius_m), 1.2 * radius_m,
          sphere_mass(1.2 * radius_m, density_kg_m3), 0, false);
    p.velocity_m_s[0] = Vec3(0.01, 0.001, 0);
    p.velocity_m_s[1] = Vec3(-0.01, 0, 0.002);
    p.spin_rad_s[0] = Vec3(0.3, -0.2, 0.5);
    Simulation sim(std::move(p), {elastic}, open_config(dt_s));
    sim.step(0);
    const double e0 = sim.energies().balance();
    double worst = 0;
    const auto steps = static_cast<std::int64_t>(std::llround(duration_s / dt_s));
    for (std::int64_t k = 0; k < steps; ++k) {
      sim.step();
      worst = std::max(worst, std::abs(sim.energies().balance() - e0) / e0);
    }
    sum += worst;
  }
  return sum / 8;
}

}  // namespace tidepile::dem
