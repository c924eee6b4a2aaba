// tidepile-flyby: the rigid-body flyby (paper §2.2, §3.2, Fig. 8) as flyby.h5: the asteroid model of
// body.h5 is given its state at perigee, integrated backward to the start distance and forward
// to the end distance, and its full motion recorded at a cadence (docs/flyby.md).
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/body/flyby.hpp"
#include "tidepile/body/layouts.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/default_scene.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/progress.hpp"

using namespace tidepile;

namespace {

cli::StageSpec make_spec() {
  namespace scene = default_scene;
  cli::ParamTable t;
  t.real("planet_gm", "m^3/s^2", scene::planet_gm_m3_s2, "planet's GM (a point mass at the SPC origin)",
         cli::positive())
      .real("planet_radius", "m", scene::planet_radius_m, "planet radius: the unit of the distances below",
            cli::positive())
      .real("perigee_distance", "planet_radius", scene::perigee_distance_planet_radii,
            "perigee distance in planet radii", cli::positive())
      .real("perigee_speed", "m/s", scene::perigee_speed_m_s, "speed at perigee (above circular: eccentricity > 0)",
            cli::positive())
      .real("start_distance", "planet_radius", scene::start_distance_planet_radii,
            "distance at which the record starts, inbound", cli::positive())
      .real("end_distance", "planet_radius", scene::end_distance_planet_radii,
            "distance at which the record ends, outbound", cli::positive())
      .integer("trajectory", "1", 1, "fiducial trajectory 1..12 (docs/flyby.md); 0: perigee_attitude below",
               cli::closed(0, 12))
      .real_list("perigee_attitude", "1", {1.0, 0.0, 0.0, 0.0},
                 "attitude quaternion (w, x, y, z) BDY->SPC at perigee when trajectory = 0 (normalised)")
      .real("spin_period", "h", scene::spin_period_h, "spin period at the spin epoch", cli::positive())
      .real_list("spin_axis", "1", {0.0, 0.0, 1.0}, "spin axis in BDY (default: short, maximum-moment axis)")
      .choice("spin_epoch", "perigee", {"perigee", "start"},
              "where the spin holds: at perigee, or at the start distance (perigee spin found by shooting)")
      .choice("torque", "body", {"body", "spheres", "gravity_gradient"},
              "force and torque summed over the spheres (exact for a sphere model), point-mass force + 2nd-order "
              "torque, or the body's own: spheres for a sphere model, gravity_gradient for the ellipsoid")
      .real("tolerance", "1", body::FlybyConfig{}.rtol, "relative tolerance of the DOP853 step control", {1e-15, 1e-3})
      .real("cadence", "s", 0.0, "sample interval of the record; 0: automatic, largest 1/2/5 x 10^k s <= (r_p/v_p)/400",
            cli::non_negative());
  return {"flyby",
          "Rigid-body flyby of the asteroid model past the planet",
          "Imposes the state at perigee (position and speed from the parameters; attitude from a fiducial "
          "trajectory 1-12 or an explicit quaternion; spin about spin_axis), integrates the rigid body "
          "(planet's point-mass gravity on every sphere, Euler's equations, DOP853 with error control) backward to "
          "the start distance and forward to the end distance, and records time, R_C, V_C, d2R_C/dt2, attitude, "
          "omega, domega/dt, planet position and marker positions at the cadence, with the errors against the "
          "analytic Kepler orbit and the invariants.",
          std::move(t),
          {{"body", "tidepile.body", "asteroid model (tidepile-rubblepile)"}},
          &body::flyby_layout(),
          "flyby.h5",
          {}};
}

struct BodyInput {
  MatN3 positions;
  VecX masses;
  double mass_kg = 0;
  Mat3 inertia;
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> marker_index;
  MatN3 marker_position;
};

BodyInput read_body(const std::filesystem::path& path) {
  const artifact::Reader r(path, body::body_layout());
  return {r.matrix<double>("/spheres/position"),    r.vector<double>("/spheres/mass"),
          r.scalar("/mass_properties/mass"),        r.matrix<double>("/mass_properties/inertia_tensor"),
          r.vector<std::int64_t>("/markers/index"), r.matrix<double>("/markers/position")};
}

Vec3 unit_vector(const cli::Params& p, const std::string& key) {
  const auto& v = p.real_list(key);
  const Vec3 x = v.size() == 3 ? Vec3(v[0], v[1], v[2]) : Vec3::Zero();
  if (!(x.norm() > 0)) throw InputError(InputProblem{"parameters", key, cli::value_text(v), "a non-zero 3-vector"});
  return x.normalized();
}

Quat explicit_attitude(const cli::Params& p) {
  const auto& v = p.real_list("perigee_attitude");
  const Eigen::Vector4d q = v.size() == 4 ? Eigen::Vector4d(v[0], v[1], v[2], v[3]) : Eigen::Vector4d::Zero();
  if (!(q.norm() > 0))
    throw InputError(InputProblem{"parameters", "perigee_attitude", cli::value_text(v), "a non-zero (w, x, y, z)"});
  return Quat(q(0), q(1), q(2), q(3)).normalized();
}

body::FlybyConfig config_from(const cli::Params& p) {
  const double R = p.real("planet_radius");
  // Checked before any work: a perigee inside the planet is a collision, not a flyby.
  if (!(p.real("perigee_distance") > 1.0))
    throw InputError(InputProblem{"parameters", "perigee_distance", cli::value_text(p.real("perigee_distance")),
                                  "more than 1 planet radius (the perigee must lie outside the planet)"});
  for (const char* end : {"start_distance", "end_distance"})
    if (!(p.real(end) > p.real("perigee_distance")))
      throw InputError(
          InputProblem{"parameters", end, cli::value_text(p.real(end)),
                       "more than perigee_distance (" + cli::value_text(p.real("perigee_distance")) + ")"});
  body::FlybyConfig c;
  c.perigee_distance_m = p.real("perigee_distance") * R;
  c.perigee_speed_m_s = p.real("perigee_speed");
  c.start_distance_m = p.real("start_distance") * R;
  c.end_distance_m = p.real("end_distance") * R;
  const int n = static_cast<int>(p.integer("trajectory"));
  c.perigee_attitude = n == 0 ? explicit_attitude(p) : body::perigee_attitude(body::fiducial_geometry(n));
  c.spin_omega_body_rad_s = unit_vector(p, "spin_axis") * (2.0 * pi / (p.real("spin_period") * seconds_per_hour));
  c.spin_epoch = body::spin_epoch_from_name(p.text("spin_epoch"));
  c.rtol = p.real("tolerance");
  c.cadence_s =
      p.real("cadence") > 0 ? p.real("cadence") : body::automatic_cadence_s(c.perigee_distance_m, c.perigee_speed_m_s);
  return c;
}

void write_record(artifact::Writer& w, const body::FlybyRecord& rec) {
  w.write("/time", rec.time_s);
  w.write("/centre/position", rec.position_m);
  w.write("/centre/velocity", rec.velocity_m_s);
  w.write("/centre/acceleration", rec.acceleration_m_s2);
  w.write("/attitude/quaternion", rec.quaternion);
  w.write("/attitude/angular_velocity", rec.omega_rad_s);
  w.write("/attitude/angular_acceleration", rec.omega_dot_rad_s2);
  w.write("/planet/position", rec.planet_position_m);
  w.write("/markers/position", rec.marker_position_m);
  w.write_scalar("/perigee/time", rec.perigee_time_s);
  w.write_scalar("/perigee/distance", rec.perigee_distance_m);
  w.write_scalar("/perigee/speed", rec.perigee_speed_m_s);
  const Eigen::Index last = rec.time_s.size() - 1;
  w.write_scalar("/spin/period_start", 2.0 * pi / rec.omega_rad_s.row(0).norm());
  w.write_scalar("/spin/period_end", 2.0 * pi / rec.omega_rad_s.row(last).norm());
  w.write("/spin/omega_perigee", rec.omega_perigee_rad_s);
  w.write_scalar("/orbit/start_time", rec.start_time_s);
  w.write_scalar("/orbit/end_time", rec.end_time_s);
  w.write_scalar("/integrator/accepted_steps", static_cast<double>(rec.stats.accepted));
  w.write_scalar("/integrator/rejected_steps", static_cast<double>(rec.stats.rejected));
  w.write_scalar("/integrator/evaluations", static_cast<double>(rec.stats.evaluations));
}

std::vector<artifact::ErrorEstimate> error_estimates(const body::FlybyErrors& e) {
  return {
      {"integration_error_estimate", e.integration_error_estimate, "1",
       "tolerance x sum of the accepted steps' local error norms (both passes): a bound on the relative global error"},
      {"orbit_position_error_relative", e.orbit_position_error_relative, "1",
       "max |R_C - R_Kepler| / |R_Kepler| over the record (includes the model's physical O((size/R)^2) departure)"},
      {"orbit_velocity_error_relative", e.orbit_velocity_error_relative, "1", "max |V_C - V_Kepler| / |V_Kepler|"},
      {"energy_drift_relative", e.energy_drift_relative, "1", "max |E - E(perigee)| / |E(perigee)|, total energy"},
      {"angular_momentum_drift_relative", e.angular_momentum_drift_relative, "1",
       "max |L - L(perigee)| / |L(perigee)|, total angular momentum about the planet"},
      {"interpolation_position_relative", e.interpolation_position_relative, "1",
       "4-point cubic interpolation of R_C at mid-samples vs the dense output, max relative"},
      {"interpolation_attitude", e.interpolation_attitude_rad, "rad",
       "4-point cubic interpolation of the quaternion at mid-samples vs the dense output, max angle"},
      {"interpolation_omega_relative", e.interpolation_omega_relative, "1",
       "4-point cubic interpolation of omega at mid-samples vs the dense output, max relative"},
      {"spin_shooting_residual_relative", e.spin_shooting_residual_relative, "1",
       "|omega(start) - requested| / |requested| (spin_epoch = start; 0 otherwise)"},
  };
}

/// The rigid body the torque model asks for; the ellipsoid model (no spheres) has only its moments.
body::RigidBody rigid_body(const cli::StageContext& ctx, const BodyInput& in) {
  const std::string& torque = ctx.params.text("torque");
  const double gm = ctx.params.real("planet_gm");
  if (in.positions.rows() == 0) {
    if (torque == "spheres")
      throw InputError(InputProblem{
          "parameters", "torque", torque,
          "body or gravity_gradient: " + ctx.input("body").string() + " is the homogeneous ellipsoid (no spheres)"});
    return body::RigidBody(in.mass_kg, in.inertia, gm);
  }
  const auto model = torque == "gravity_gradient" ? body::TorqueModel::gravity_gradient : body::TorqueModel::spheres;
  return body::RigidBody(in.positions, in.masses, in.inertia, gm, model);
}

void run(cli::StageContext& ctx) {
  const cli::Params& p = ctx.params;
  const BodyInput in = read_body(ctx.input("body"));
  const body::RigidBody model = rigid_body(ctx, in);
  const body::FlybyConfig config = config_from(p);
  const body::KeplerOrbit orbit(p.real("planet_gm"), config.perigee_distance_m, config.perigee_speed_m_s);
  const double span_s =
      orbit.time_to_distance_s(config.start_distance_m) + orbit.time_to_distance_s(config.end_distance_m);
  Progress progress(ctx.spec.executable(), span_s);
  const body::FlybyRecord rec =
      body::run_flyby(model, in.marker_position, config, [&](double t) { progress.update(t); });
  progress.finish(span_s);
  spdlog::info(
      "{}: {} samples, {} steps ({} rejected), orbit error {:.2e}, energy drift {:.2e}, spin period {:.3f} h -> "
      "{:.3f} h",
      ctx.spec.executable(), rec.time_s.size(), rec.stats.accepted, rec.stats.rejected,
      rec.errors.orbit_position_error_relative, rec.errors.energy_drift_relative,
      2.0 * pi / rec.omega_rad_s.row(0).norm() / seconds_per_hour,
      2.0 * pi / rec.omega_rad_s.row(rec.time_s.size() - 1).norm() / seconds_per_hour);

  artifact::Writer w(ctx.output, body::flyby_layout());
  write_record(w, rec);
  w.write("/markers/index", in.marker_index);
  w.write("/markers/body_position", in.marker_position);
  w.write_scalar("/orbit/gm", p.real("planet_gm"));
  w.write_scalar("/orbit/eccentricity", orbit.eccentricity());
  w.write_scalar("/orbit/semi_major_axis", orbit.semi_major_axis_m());
  w.write_scalar("/orbit/v_infinity", orbit.v_infinity_m_s());
  w.write_string("/orbit/torque_model",
                 model.torque_model() == body::TorqueModel::spheres ? "spheres" : "gravity_gradient");
  const int n = static_cast<int>(p.integer("trajectory"));
  const body::FiducialGeometry g =
      n > 0 ? body::fiducial_geometry(n)
            : body::FiducialGeometry{config.perigee_attitude.conjugate() * Vec3(-Vec3::UnitX()),
                                     config.perigee_attitude.conjugate() * Vec3(Vec3::UnitZ())};
  w.write_scalar("/trajectory/number", n);
  w.write("/trajectory/planet_direction_body", g.planet_direction_body);
  w.write("/trajectory/orbit_normal_body", g.orbit_normal_body);
  w.write_string("/spin/epoch", p.text("spin_epoch"));
  w.write_string("/integrator/name", "DOP853 (Hairer), dense output of order 7, quaternion renormalised each step");
  w.write_scalar("/integrator/relative_tolerance", config.rtol);
  w.write_scalar("/integrator/cadence", config.cadence_s);
  w.commit(ctx.provenance(error_estimates(rec.errors)));
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
