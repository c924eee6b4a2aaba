#pragma once
// Shared set-up of the body tests: the default ellipsoid and sphere models in their body frame.
#include "tidepile/body/ellipsoid.hpp"
#include "tidepile/body/flyby.hpp"
#include "tidepile/body/mass_properties.hpp"
#include "tidepile/body/packing.hpp"
#include "tidepile/body/rigid_body.hpp"
#include "tidepile/core/default_scene.hpp"

namespace tidepile::body::testing {

namespace scene = default_scene;

inline Ellipsoid default_ellipsoid() {
  return Ellipsoid::from_ratios(Vec3(scene::shape_ratio_x, scene::shape_ratio_y, scene::shape_ratio_z),
                                scene::equivalent_radius_m);
}

/// A sphere model moved to its principal-axis frame, with masses and BDY mass properties.
struct Model {
  SphereSet spheres;
  VecX masses;
  MassProperties properties;
};

inline Model to_model(const SphereSet& spheres) {
  const VecX masses = sphere_masses(spheres, scene::body_mass_kg);
  const SphereSet body = to_body_frame(spheres, mass_properties(spheres, masses));
  return {body, masses, mass_properties(body, masses)};
}

inline Model lattice_model(long long count) {
  return to_model(lattice_fill_to_count(default_ellipsoid(), Lattice::hcp, count).spheres);
}

inline RigidBody rigid_body(const Model& m, double gm = scene::planet_gm_m3_s2,
                            TorqueModel torque = TorqueModel::spheres) {
  return RigidBody(m.spheres.centre_m, m.masses, m.properties.inertia_kg_m2, gm, torque);
}

/// The default encounter (SPEC §3) with fiducial trajectory `number`, spin at perigee.
inline FlybyConfig default_flyby(int number = 1) {
  const double R = scene::planet_radius_m;
  FlybyConfig c;
  c.perigee_distance_m = scene::perigee_distance_planet_radii * R;
  c.perigee_speed_m_s = scene::perigee_speed_m_s;
  c.start_distance_m = scene::start_distance_planet_radii * R;
  c.end_distance_m = scene::end_distance_planet_radii * R;
  c.perigee_attitude = perigee_attitude(fiducial_geometry(number));
  c.spin_omega_body_rad_s = Vec3(0, 0, 2.0 * M_PI / (scene::spin_period_h * 3600.0));
  return c;
}

inline MatN3 marker_positions(const Model& m) {
  MatN3 out(3, 3);
  const auto idx = choose_markers(m.spheres);
  for (int k = 0; k < 3; ++k) out.row(k) = m.spheres.centre_m.row(idx[static_cast<std::size_t>(k)]);
  return out;
}

}  // namespace tidepile::body::testing
