#pragma once
// Small scenes shared by the DEM tests.
#include <memory>

#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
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

}  // namespace tidepile::dem::test
