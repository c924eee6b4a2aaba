#pragma once
// Small scenes shared by the DEM tests.
#include <cmath>
#include <memory>

#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/rng.hpp"
#include "tidepile/dem/contact_model.hpp"
#include "tidepile/dem/contact_params.hpp"
#include "tidepile/dem/simulation.hpp"

namespace tidepile::dem::test {

inline constexpr double radius_m = 0.01;
inline constexpr double density_kg_m3 = 2500;

inline double sphere_mass_kg(double r = radius_m) { return density_kg_m3 * 4.0 / 3.0 * pi * r * r * r; }

inline Material custom_material(double mu_s, double mu_r, double mu_t, double eps_n, double eps_t, double k_n,
                                double k_t) {
  return Material{"custom", mu_s, mu_r, mu_t, eps_n, eps_t, k_n, k_t};
}

inline SimulationConfig open_config(double dt_s, double skin_m = 1e-3) {
  SimulationConfig c;
  c.dt_s = dt_s;
  c.skin_m = skin_m;
  return c;
}

/// One sphere resting on the plane z = 0 (at the equilibrium overlap under gravity g) with the
/// given material; the plane is the only wall.
inline std::unique_ptr<Simulation> sphere_on_plane(const Material& m, double g_m_s2, double dt_s,
                                                   const Vec3& gravity_direction = -Vec3::UnitZ(),
                                                   RollingModel rolling = RollingModel::constant_torque) {
  Particles p;
  const double mass = sphere_mass_kg();
  const double normal_g = -gravity_direction.z() * g_m_s2;
  const double overlap = mass * normal_g / m.k_n_kg_s2;
  p.add(1, Vec3(0, 0, radius_m - overlap), radius_m, mass, 0, false);
  SimulationConfig config = open_config(dt_s);
  config.rolling_model = rolling;
  auto sim = std::make_unique<Simulation>(std::move(p), std::vector<Material>{m}, config);
  sim->add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
  sim->add_force_term(std::make_unique<UniformGravity>(g_m_s2 * gravity_direction));
  return sim;
}

/// A loose cluster of n spheres with random radii and velocities in open space (no walls, no field).
inline Particles cluster(int n, std::uint64_t seed, double speed_m_s, double spacing = 2.6) {
  Rng rng(seed);
  Particles p;
  const int side = static_cast<int>(std::ceil(std::cbrt(n)));
  for (int k = 0; k < n; ++k) {
    const Vec3 cell(k % side, (k / side) % side, k / (side * side));
    const double r = rng.uniform(0.8, 1.2) * radius_m;
    const std::size_t i = p.add(k, cell * spacing * radius_m, r, sphere_mass_kg(r), 0, false);
    p.velocity_m_s[i] = speed_m_s * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    p.spin_rad_s[i] = speed_m_s / r * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  return p;
}

/// A column of grains (spacing × r apart, lowest layer touching the floor) settling in a cylinder
/// under gravity g: all the ledgers move.
inline std::unique_ptr<Simulation> settling_column(const Material& m, double dt_s, double spacing, double g_m_s2,
                                                   RollingModel rolling = RollingModel::constant_torque) {
  Particles p = cluster(40, 11, 0.005, spacing);
  for (Vec3& x : p.position_m) x += Vec3(-0.04, -0.04, 1.25 * radius_m);
  SimulationConfig config = open_config(dt_s);
  config.rolling_model = rolling;
  auto sim = std::make_unique<Simulation>(std::move(p), std::vector<Material>{m}, config);
  sim->add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
  sim->add_wall(CylinderWall{Vec3::Zero(), Vec3::UnitZ(), 0.08, 0.2, 0});
  sim->add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -g_m_s2)));
  return sim;
}

inline Material stiffened(Material m, double factor) {
  m.k_n_kg_s2 *= factor;
  m.k_t_kg_s2 *= factor;
  return m;
}

/// t_c of the lightest pair of the column (radii ≥ 0.8 r).
inline double smallest_contact_duration_s(const Material& m) {
  return contact_duration_s(m.k_n_kg_s2, sphere_mass_kg(0.8 * radius_m) / 2, m.eps_n);
}

/// |Δ balance| relative to the energy that went through the ledgers (kinetic + dissipated).
inline double balance_error(Simulation& sim, std::int64_t steps) {
  sim.step(0);
  const double b0 = sim.energies().balance();
  sim.step(steps);
  const Energies e = sim.energies();
  return std::abs(e.balance() - b0) / (e.kinetic() + e.dissipated_J + std::abs(e.external_work_J));
}
}  // namespace tidepile::dem::test
