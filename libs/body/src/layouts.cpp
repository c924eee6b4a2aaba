#include "tidepile/body/layouts.hpp"

namespace tidepile::body {

using artifact::DType;

const artifact::Layout& body_layout() {
  static const artifact::Layout layout{
      "tidepile.body",
      1,
      "Rigid rubble-pile model of the asteroid: spheres in the body frame BDY (origin at the centre of mass, axes "
      "along the principal axes: x smallest moment = long axis, z largest = short axis), mass properties, markers",
      {
          {"/spheres/position", DType::f64, {-1, 3}, "m", "sphere centres in BDY"},
          {"/spheres/radius", DType::f64, {-1}, "m", "sphere radii"},
          {"/spheres/mass", DType::f64, {-1}, "kg", "sphere masses (one material: proportional to volume)"},
          {"/model/kind", DType::str, {}, "", "'lattice' (equal spheres, close packed) or 'bimodal' (random)"},
          {"/model/description", DType::str, {}, "", "how the spheres were placed (lattice, radius, offset or seed)"},
          {"/model/target_count", DType::f64, {}, "1", "sphere count asked for (lattice) or the sum of the species"},
          {"/model/count", DType::f64, {}, "1", "sphere count obtained"},
          {"/shape/semi_axes", DType::f64, {3}, "m", "semi-axes (a, b, c) of the bounding ellipsoid (centres inside)"},
          {"/shape/volume", DType::f64, {}, "m^3", "volume of the bounding ellipsoid"},
          {"/mass_properties/mass", DType::f64, {}, "kg", "total mass"},
          {"/mass_properties/mass_source",
           DType::str,
           {},
           "",
           "'mass' (total mass given) or 'density' (bulk density x ellipsoid volume)"},
          {"/mass_properties/bulk_density", DType::f64, {}, "kg/m^3", "total mass / ellipsoid volume"},
          {"/mass_properties/inertia_tensor",
           DType::f64,
           {3, 3},
           "kg m^2",
           "inertia tensor about the centre of mass in BDY (diagonal up to round-off)"},
          {"/mass_properties/principal_moments", DType::f64, {3}, "kg m^2", "I1 <= I2 <= I3"},
          {"/mass_properties/shape_factor", DType::f64, {}, "1", "sigma = (I2 - I1)/(I3 - I1) (paper Eq. 4)"},
          {"/mass_properties/construction_centre_of_mass",
           DType::f64,
           {3},
           "m",
           "centre of mass in the construction frame (ellipsoid centred, axes along its semi-axes)"},
          {"/mass_properties/construction_principal_axes",
           DType::f64,
           {3, 3},
           "1",
           "columns: the BDY axes in the construction frame (a proper rotation)"},
          {"/homogeneous_ellipsoid/principal_moments",
           DType::f64,
           {3},
           "kg m^2",
           "principal moments of the homogeneous ellipsoid of the same mass, for comparison"},
          {"/homogeneous_ellipsoid/shape_factor", DType::f64, {}, "1", "its shape factor"},
          {"/markers/index", DType::i64, {3}, "1", "indices of the three attitude-marker spheres"},
          {"/markers/position", DType::f64, {3, 3}, "m", "marker centres in BDY (rows)"},
      }};
  return layout;
}

const artifact::Layout& flyby_layout() {
  static const artifact::Layout layout{
      "tidepile.flyby",
      1,
      "Rigid-body flyby: the asteroid's motion through the encounter, one forward-in-time record with t = 0 at the "
      "imposed perigee. SPC: planet at the origin, perigee on +x, velocity +y there, orbit normal +z. Quaternions "
      "(w, x, y, z) map BDY to SPC. Sampled at t = k * cadence plus the two ends (docs/flyby.md)",
      {
          {"/time", DType::f64, {-1}, "s", "sample times, t = 0 at perigee", true, true},
          {"/centre/position", DType::f64, {-1, 3}, "m", "R_C, centre of mass in SPC", true, true},
          {"/centre/velocity", DType::f64, {-1, 3}, "m/s", "V_C = dR_C/dt in SPC", true, true},
          {"/centre/acceleration",
           DType::f64,
           {-1, 3},
           "m/s^2",
           "d2R_C/dt2 in SPC (force on the model / mass)",
           true,
           true},
          {"/attitude/quaternion", DType::f64, {-1, 4}, "1", "attitude (w, x, y, z), BDY -> SPC", true, true},
          {"/attitude/angular_velocity", DType::f64, {-1, 3}, "rad/s", "omega in BDY", true, true},
          {"/attitude/angular_acceleration",
           DType::f64,
           {-1, 3},
           "rad/s^2",
           "d~omega/dt in BDY from Euler's equations with the torque at that instant",
           true,
           true},
          {"/planet/position", DType::f64, {-1, 3}, "m", "planet centre in SPC (fixed at the origin)", true, true},
          {"/markers/position",
           DType::f64,
           {-1, 9},
           "m",
           "the three markers in SPC: marker k at columns 3k..3k+2",
           true,
           true},
          {"/markers/index", DType::i64, {3}, "1", "marker sphere indices in body.h5"},
          {"/markers/body_position", DType::f64, {3, 3}, "m", "marker centres in BDY (rows)"},
          {"/perigee/time", DType::f64, {}, "s", "perigee time found in the record (root of R.V)"},
          {"/perigee/distance", DType::f64, {}, "m", "perigee distance found in the record"},
          {"/perigee/speed", DType::f64, {}, "m/s", "speed at that time"},
          {"/orbit/gm", DType::f64, {}, "m^3/s^2", "planet GM"},
          {"/orbit/eccentricity", DType::f64, {}, "1", "of the Kepler orbit with the imposed perigee"},
          {"/orbit/semi_major_axis", DType::f64, {}, "m", "a (negative: hyperbola)"},
          {"/orbit/v_infinity", DType::f64, {}, "m/s", "hyperbolic excess speed (0 for an ellipse)"},
          {"/orbit/start_time", DType::f64, {}, "s", "first sample: the Kepler orbit at the start distance inbound"},
          {"/orbit/end_time", DType::f64, {}, "s", "last sample: the Kepler orbit at the end distance outbound"},
          {"/orbit/torque_model", DType::str, {}, "", "'spheres' (summed, exact) or 'gravity_gradient'"},
          {"/trajectory/number", DType::f64, {}, "1", "fiducial trajectory 1..12, 0: explicit attitude"},
          {"/trajectory/planet_direction_body", DType::f64, {3}, "1", "unit vector body -> planet at perigee, BDY"},
          {"/trajectory/orbit_normal_body", DType::f64, {3}, "1", "orbit normal at perigee, BDY"},
          {"/spin/epoch", DType::str, {}, "", "'perigee' or 'start': where the requested spin holds"},
          {"/spin/omega_perigee", DType::f64, {3}, "rad/s", "omega in BDY at perigee (imposed or found by shooting)"},
          {"/spin/period_start", DType::f64, {}, "s", "2 pi / |omega| at the first sample"},
          {"/spin/period_end", DType::f64, {}, "s", "2 pi / |omega| at the last sample"},
          {"/integrator/name", DType::str, {}, "", "integrator and its settings"},
          {"/integrator/relative_tolerance", DType::f64, {}, "1", "rtol of the step control"},
          {"/integrator/accepted_steps", DType::f64, {}, "1", "both passes"},
          {"/integrator/rejected_steps", DType::f64, {}, "1", "both passes"},
          {"/integrator/evaluations", DType::f64, {}, "1", "right-hand-side evaluations, both passes"},
          {"/integrator/cadence", DType::f64, {}, "s", "sample interval"},
      }};
  return layout;
}

}  // namespace tidepile::body
