// tidepile-reshape: the flexible rubble pile through the encounter (paper §3.1, Tables 2-3, Fig. 6):
// the boulders of body.h5 with self-gravity and soft-sphere contacts, spun up and settled in
// isolation, then flown past the planet along the flyby's orbit; the shape factor's largest change.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <optional>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/body/flyby.hpp"
#include "tidepile/body/layouts.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/default_scene.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/progress.hpp"
#include "tidepile/dem/self_gravity.hpp"
#include "tidepile/reshape/diagnostics.hpp"
#include "tidepile/reshape/reshape_artifact.hpp"
#include "tidepile/reshape/reshape_run.hpp"
#include "tidepile/reshape/rigid_companion.hpp"

using namespace tidepile;

namespace {

cli::StageSpec make_spec() {
  namespace scene = default_scene;
  cli::ParamTable t;
  t.choice("material", "gravel", {"gravel", "glass_beads", "smooth"},
           "friction and restitution of the boulders (paper Table 1); k_n, k_t are rescaled (overlap_target)")
      .real("bulk_density", "kg/m^3", 0.0, "rescale the sphere masses to this bulk density x ellipsoid volume; 0: keep",
            cli::non_negative())
      .real("overlap_target", "1", 0.005, "static overlap under self-gravity (SRM12 eq. 5) that fixes k_n",
            {1e-6, 0.01, false, false})
      .real("samples_per_contact", "1", 30.0, "dt = t_c / samples_per_contact when dt = 0", cli::at_least(10))
      .real("dt", "s", 0.0, "time step; 0: from samples_per_contact", cli::non_negative())
      .real("skin", "m", 0.5, "Verlet skin", cli::positive())
      .real("overlap_limit", "1", 0.05, "stop when an overlap exceeds this fraction of the smaller radius",
            {0.0, 0.5, true, false})
      .choice("rolling_model", "srm12_held", {std::begin(dem::rolling_model_names), std::end(dem::rolling_model_names)},
              std::string(dem::rolling_model_help) +
                  "; here srm12_held by default: with srm12 a random (bimodal) pile never comes to rest, it creeps "
                  "by 1e-3 in sigma over the window (docs/reshape.md)")
      .flag("spring_turns", true,
            "the tangential spring turns with its pair about the contact normal (frame indifference; docs/reshape.md: "
            "without it a spinning pile's springs turn against it and it never comes to rest); false: kept in the "
            "tangent plane only, as LAMMPS and this stage before 2026-12-25")
      .choice("gravity", "direct", {"direct", "tree"}, "self-gravity: direct summation or Barnes-Hut octree")
      .real("opening_angle", "1", 0.5, "Barnes-Hut opening angle (gravity = tree)", {0.05, 1.2})
      .integer("gravity_refresh", "1", 10,
               "steps between exact self-gravity evaluations; in between, the last ones turned with the pile's rigid "
               "rotation (docs/reshape.md: 10 changes delta sigma/sigma of the 2855-boulder run by 1e-5 of itself "
               "for 1/7 of the CPU); the error this makes is measured and recorded (gravity_prediction_error)",
               cli::closed(1, 1000))
      .real("spin_period", "h", scene::spin_period_h, "spin period given at the spin-up", cli::positive())
      .real_list("spin_axis", "1", {0.0, 0.0, 1.0}, "spin axis in BDY (default: short, maximum-moment axis)")
      .real("settle_restitution", "1", 0.3,
            "normal restitution of the first, damped settling phase (the material's own afterwards); 1: no such phase",
            {0.05, 1.0})
      .real("settle_damped", "s", 6000.0, "duration of the damped settling phase", cli::non_negative())
      .real("settle_min", "s", 2000.0, "shortest settling with the material's own constants (settle_rule=sigma)",
            cli::non_negative())
      .real("settle_max", "s", 40000.0,
            "longest settling with the material's own constants; not steady by then is reported (steady = 0)",
            cli::positive())
      .real("settle_check", "s", 500.0, "interval of the settling checks (sigma, or the kinetic energy at rest)",
            cli::positive())
      .real("settle_tolerance", "1", 1e-4,
            "steady: |d sigma|/sigma below this for 3 consecutive checks (settle_rule=sigma)", cli::positive())
      .choice("settle_rule", "rest", {"rest", "sigma"},
              "the second settling phase: rest, the motion relative to the pile's rigid rotation damped "
              "(settle_damping_time) until its kinetic energy is below settle_energy of the rotation's, then held "
              "undamped below it for settle_hold (the paper's 'equilibrated' pile); sigma, until sigma is steady "
              "(settle_tolerance, settle_min; before 2026-12-25), which leaves piles that creep")
      .real("settle_damping_time", "s", 200.0,
            "e-folding time of the damping of the relative motion (settle_rule=rest)", cli::positive())
      .real("settle_energy", "1", 1e-9,
            "settled: the kinetic energy relative to the rigid rotation below this fraction of the rotation's "
            "(settle_rule=rest)",
            cli::positive())
      .real("settle_hold", "s", 4000.0, "how long the pile must stay below settle_energy undamped (settle_rule=rest)",
            cli::positive())
      .real("shape_tolerance", "1", 0.05,
            "the pile holds its shape when the settled axis ratios a/c, b/c are within this of the built ones",
            cli::positive())
      .flag("encounter_if_collapsed", false, "run the encounter also when the pile did not hold its shape")
      .flag("no_flyby", false,
            "reference run: the same duration in isolation (no tide), for the drift floor of delta sigma / sigma")
      .real("planet_gm", "m^3/s^2", scene::planet_gm_m3_s2, "planet's GM", cli::positive())
      .real("planet_radius", "m", scene::planet_radius_m, "planet radius: the unit of the distances below",
            cli::positive())
      .real("perigee_distance", "planet_radius", scene::perigee_distance_planet_radii, "perigee distance",
            cli::positive())
      .real("perigee_speed", "m/s", scene::perigee_speed_m_s, "speed at perigee", cli::positive())
      .real("start_distance", "planet_radius", scene::start_distance_planet_radii, "encounter start, inbound",
            cli::positive())
      .real("end_distance", "planet_radius", scene::end_distance_planet_radii, "encounter end, outbound",
            cli::positive())
      .integer("trajectory", "1", 1, "fiducial trajectory 1..12 (docs/flyby.md): the attitude at perigee",
               cli::closed(1, 12))
      .real("sample_interval", "s", 60.0, "interval of the sigma / spin / energy samples", cli::positive());
  return {"reshape",
          "Flexible rubble pile through the encounter: shape factor change",
          "Loads the spheres of body.h5 (masses rescaled to bulk_density when set), gives them soft-sphere contacts "
          "of `material` with k_n, k_t scaled so that the static overlap under self-gravity is overlap_target, spins "
          "the pile up to spin_period, settles it in isolation (self-gravity, direct or tree) until sigma is steady, "
          "checks that it holds the ellipsoid's shape, then flies it past the planet from start_distance to "
          "end_distance along the Kepler orbit of the perigee conditions (the flyby's), with the attitude of "
          "fiducial `trajectory` at perigee, in the centre-of-mass frame with the tidal term. Records sigma, "
          "principal moments, spin, energies over time and the largest net change of sigma (paper Tables 2-3).",
          std::move(t),
          {{"body", "tidepile.body", "asteroid model (tidepile-rubblepile)"}},
          &reshape::reshape_layout(),
          "reshape.h5",
          {}};
}

struct Body {
  dem::Particles boulders;
  double volume_m3 = 0, sigma = 0;
  Vec3 semi_axes_m = Vec3::Zero();
};

Body read_body(const std::filesystem::path& path, double bulk_density_kg_m3) {
  const artifact::Reader r(path, body::body_layout());
  const MatN3 position = r.matrix<double>("/spheres/position");
  const VecX radius = r.vector<double>("/spheres/radius");
  VecX mass = r.vector<double>("/spheres/mass");
  Body b;
  b.volume_m3 = r.scalar("/shape/volume");
  b.semi_axes_m = r.vector<double>("/shape/semi_axes");
  if (bulk_density_kg_m3 > 0) mass *= bulk_density_kg_m3 * b.volume_m3 / mass.sum();
  for (Eigen::Index i = 0; i < position.rows(); ++i)
    b.boulders.add(i, position.row(i).transpose(), radius(i), mass(i), 0, false);
  b.sigma = reshape::pile_state(b.boulders).shape_factor;
  return b;
}

Vec3 spin_axis(const cli::Params& p) {
  const auto& v = p.real_list("spin_axis");
  const Vec3 x = v.size() == 3 ? Vec3(v[0], v[1], v[2]) : Vec3::Zero();
  if (!(x.norm() > 0))
    throw InputError(InputProblem{"parameters", "spin_axis", cli::value_text(v), "a non-zero 3-vector"});
  return x.normalized();
}

/// Axis ratios a/c, b/c of the equivalent ellipsoid.
Eigen::Vector2d ratios(const Vec3& semi_axes) { return {semi_axes.x() / semi_axes.z(), semi_axes.y() / semi_axes.z()}; }

/// Phase 1 and phase 2 settling as one record: the steadiness and scatter are phase 2's.
reshape::SettleResult merge(reshape::SettleResult damped, const reshape::SettleResult& own) {
  const double drift = std::max(damped.angular_momentum_drift_relative, own.angular_momentum_drift_relative);
  if (!damped.samples.empty()) damped.samples.pop_back();  // phase 2 starts where phase 1 ended
  damped.samples.insert(damped.samples.end(), own.samples.begin(), own.samples.end());
  damped.steady = own.steady, damped.sigma_scatter = own.sigma_scatter;
  damped.angular_momentum_drift_relative = drift;
  return damped;
}

struct Run {
  Body body;
  reshape::ContactChoice contacts;
  reshape::SettleResult settled;
  reshape::EncounterResult encounter;
  Vec3 settled_semi_axes = Vec3::Zero();
  bool holds_shape = false, encountered = false;
  std::string message;
  Mat3 sim_to_spc = Mat3::Identity();
  double orbit_start_s = 0, orbit_end_s = 0;
  std::int64_t steps = 0;
  double gravity_prediction_error = 0;           ///< SelfGravity::max_prediction_error over both phases
  std::optional<reshape::RigidCompanion> rigid;  ///< the encounter flown rigid (not for the reference run)
};

void write_series(artifact::Writer& w, const std::string& g, const std::vector<reshape::Sample>& samples) {
  const auto n = static_cast<Eigen::Index>(samples.size());
  VecX t(n), dist(n), sigma(n), kin(n), internal(n), bal(n), overlap(n);
  MatN3 moments(n, 3), omega(n, 3), am(n, 3);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& s = samples[static_cast<std::size_t>(k)];
    t(k) = s.time_s, dist(k) = s.planet_distance_m, sigma(k) = s.shape_factor, kin(k) = s.kinetic_J;
    internal(k) = s.internal_kinetic_J;
    bal(k) = s.energy_balance_J, overlap(k) = s.max_overlap_fraction;
    moments.row(k) = s.principal_moments_kg_m2, omega.row(k) = s.omega_rad_s, am.row(k) = s.angular_momentum_kg_m2_s;
  }
  w.write(g + "/time", t);
  w.write(g + "/planet_distance", dist);
  w.write(g + "/shape_factor", sigma);
  w.write(g + "/principal_moments", moments);
  w.write(g + "/omega", omega);
  w.write(g + "/angular_momentum", am);
  w.write(g + "/kinetic_energy", kin);
  w.write(g + "/internal_kinetic_energy", internal);
  w.write(g + "/energy_balance", bal);
  w.write(g + "/max_overlap", overlap);
}

double balance_drift_relative(const std::vector<reshape::Sample>& samples) {
  double drift = 0, scale = 1e-300;
  for (const auto& s : samples) {
    drift = std::max(drift, std::abs(s.energy_balance_J - samples.front().energy_balance_J));
    scale = std::max(scale, s.kinetic_J);
  }
  return drift / scale;
}

void write_summary(artifact::Writer& w, const cli::Params& p, const Run& run, const dem::Simulation& sim) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto& enc = run.encounter.samples;
  const double mass = reshape::pile_state(sim.particles()).mass_kg;
  const double density = mass / run.body.volume_m3;
  const double radius = p.real("planet_radius");
  const double planet_density =
      3 * p.real("planet_gm") / (4 * pi * gravitational_constant_m3_kg_s2 * std::pow(radius, 3));
  double overlap = 0;
  for (const auto& s : run.settled.samples) overlap = std::max(overlap, s.max_overlap_fraction);
  for (const auto& s : enc) overlap = std::max(overlap, s.max_overlap_fraction);
  const auto period_h = [](const Vec3& omega) { return 2 * pi / omega.norm() / seconds_per_hour; };
  w.write_scalar("/summary/bulk_density", density);
  w.write_scalar("/summary/perigee_distance_planet_radii", p.real("perigee_distance"));
  w.write_scalar("/summary/roche_limit_planet_radii", reshape::fluid_roche_limit_planet_radii(planet_density, density));
  w.write_scalar("/summary/boulders", static_cast<double>(sim.particles().size()));
  w.write_scalar("/summary/no_flyby", p.flag("no_flyby") ? 1.0 : 0.0);
  w.write_scalar("/summary/holds_shape", run.holds_shape ? 1.0 : 0.0);
  w.write_scalar("/summary/steady", run.settled.steady ? 1.0 : 0.0);
  w.write_scalar("/summary/sigma_noise", run.settled.sigma_scatter);
  w.write_scalar("/summary/max_overlap", overlap);
  w.write_scalar("/summary/steps", static_cast<double>(run.steps));
  if (enc.empty()) {
    for (const char* key :
         {"sigma_initial", "sigma_final", "delta_sigma_over_sigma", "delta_sigma_over_sigma_final", "spin_period_start",
          "spin_period_end", "spin_period_change_relative", "spin_axis_change", "rigid_spin_period_change_relative",
          "perigee_attitude_offset", "max_relative_displacement_over_radius", "displaced_boulders"})
      w.write_scalar(std::string("/summary/") + key, nan);
    return;
  }
  const auto& first = enc.front();
  const auto& last = enc.back();
  const reshape::Rearrangement moved =
      reshape::rearrangement(run.encounter.start_position_m, sim.particles().position_m, sim.particles());
  w.write_scalar("/summary/sigma_initial", first.shape_factor);
  w.write_scalar("/summary/sigma_final", last.shape_factor);
  w.write_scalar("/summary/delta_sigma_over_sigma", reshape::max_relative_sigma_change(enc));
  w.write_scalar("/summary/delta_sigma_over_sigma_final",
                 std::abs(last.shape_factor - first.shape_factor) / first.shape_factor);
  w.write_scalar("/summary/spin_period_start", period_h(first.omega_rad_s));
  w.write_scalar("/summary/spin_period_end", period_h(last.omega_rad_s));
  w.write_scalar("/summary/spin_period_change_relative", period_h(last.omega_rad_s) / period_h(first.omega_rad_s) - 1);
  const double cosine = std::clamp(first.omega_rad_s.normalized().dot(last.omega_rad_s.normalized()), -1.0, 1.0);
  w.write_scalar("/summary/spin_axis_change", std::acos(cosine) * deg_per_rad);
  w.write_scalar("/summary/rigid_spin_period_change_relative", run.rigid ? run.rigid->spin_period_change : nan);
  w.write_scalar("/summary/perigee_attitude_offset",
                 run.rigid ? run.rigid->perigee_attitude_offset_rad * deg_per_rad : nan);
  w.write_scalar("/summary/max_relative_displacement_over_radius", moved.max_relative_over_radius);
  w.write_scalar("/summary/displaced_boulders", static_cast<double>(moved.beyond_tenth_radius));
  spdlog::info(
      "delta sigma / sigma = {:.3e} (noise floor {:.1e}); spin period {:.4f} h -> {:.4f} h; largest "
      "relative displacement {:.3g} radii",
      reshape::max_relative_sigma_change(enc), run.settled.sigma_scatter, period_h(first.omega_rad_s),
      period_h(last.omega_rad_s), moved.max_relative_over_radius);
}

void write_output(const cli::StageContext& ctx, const Run& run, const dem::Simulation& sim) {
  const cli::Params& p = ctx.params;
  const auto& b = sim.particles();
  const auto n = static_cast<Eigen::Index>(b.size());
  artifact::Writer w(ctx.output, reshape::reshape_layout());
  w.write("/boulders/radius", VecX(Eigen::Map<const VecX>(b.radius_m.data(), n)));
  w.write("/boulders/mass", VecX(Eigen::Map<const VecX>(b.mass_kg.data(), n)));
  w.write("/encounter_start/position", to_rows(run.encountered ? run.encounter.start_position_m : b.position_m));
  w.write("/final/position", to_rows(b.position_m));
  w.write("/final/velocity", to_rows(b.velocity_m_s));
  const auto& c = run.contacts;
  w.write_string("/contacts/material", c.material.name);
  w.write_scalar("/contacts/k_n", c.material.k_n_kg_s2);
  w.write_scalar("/contacts/k_t", c.material.k_t_kg_s2);
  w.write_scalar("/contacts/stiffness_scale", c.stiffness_scale);
  w.write_scalar("/contacts/overlap_target", c.overlap_target);
  w.write_scalar("/contacts/overlap_spin_estimate", c.overlap_spin_estimate);
  w.write_scalar("/contacts/surface_gravity", c.surface_gravity_m_s2);
  w.write_scalar("/contacts/contact_duration", c.contact_duration_s);
  w.write_scalar("/contacts/dt", sim.config().dt_s);
  w.write_scalar("/preparation/sigma_body", run.body.sigma);
  w.write_scalar("/preparation/sigma_settled", run.settled.samples.back().shape_factor);
  w.write("/preparation/semi_axes_body",
          reshape::equivalent_semi_axes_m(run.settled.samples.front().principal_moments_kg_m2,
                                          reshape::pile_state(b).mass_kg));
  w.write("/preparation/semi_axes_settled", run.settled_semi_axes);
  w.write_scalar("/preparation/settle_time", run.settled.samples.back().time_s);
  w.write_scalar("/preparation/steady", run.settled.steady ? 1.0 : 0.0);
  w.write_scalar("/preparation/holds_shape", run.holds_shape ? 1.0 : 0.0);
  w.write_string("/preparation/message", run.message);
  w.write_scalar("/orbit/gm", p.real("planet_gm"));
  w.write_scalar("/orbit/perigee_distance", p.real("perigee_distance") * p.real("planet_radius"));
  w.write_scalar("/orbit/perigee_speed", p.real("perigee_speed"));
  w.write_scalar("/orbit/eccentricity",
                 body::KeplerOrbit(p.real("planet_gm"), p.real("perigee_distance") * p.real("planet_radius"),
                                   p.real("perigee_speed"))
                     .eccentricity());
  w.write_scalar("/orbit/start_time", run.orbit_start_s);
  w.write_scalar("/orbit/end_time", run.orbit_end_s);
  w.write("/orbit/sim_to_spc", Mat3(run.sim_to_spc));
  write_series(w, "/settle", run.settled.samples);
  write_series(w, "/encounter", run.encounter.samples);
  write_summary(w, p, run, sim);
  w.commit(ctx.provenance(
      {{"angular_momentum_drift_isolated", run.settled.angular_momentum_drift_relative, "1",
        "max |L(t) - L(0)| / |L(0)| while settling in isolation (conserved: integration and summation error)"},
       {"energy_balance_drift_settle", balance_drift_relative(run.settled.samples), "1",
        "max |balance(t) - balance(0)| / max kinetic energy while settling (docs/physics.md ledger)"},
       {"energy_balance_drift_encounter",
        run.encounter.samples.empty() ? 0.0 : balance_drift_relative(run.encounter.samples), "1",
        "the same over the encounter (tidal work included)"},
       {"sigma_noise", run.settled.sigma_scatter, "1",
        "(max - min)/mean of sigma over the last settling checks: the resolution of delta sigma / sigma"},
       {"gravity_prediction_error", run.gravity_prediction_error, "1",
        "max |a_predicted - a_exact| / rms |a| of the self-gravity turned with the rigid rotation between exact "
        "evaluations (gravity_refresh > 1; 0 otherwise)"}}));
}

void run(cli::StageContext& ctx) {
  const cli::Params& p = ctx.params;
  Run run;
  run.body = read_body(ctx.input("body"), p.real("bulk_density"));
  const double spin_rate = 2 * pi / (p.real("spin_period") * seconds_per_hour);
  const double r_eq = std::cbrt(3 * run.body.volume_m3 / (4 * pi));
  run.contacts = reshape::choose_contacts(dem::material_by_name(p.text("material")), run.body.boulders, r_eq,
                                          run.body.semi_axes_m.maxCoeff(), spin_rate, p.real("overlap_target"),
                                          p.real("samples_per_contact"), gravitational_constant_m3_kg_s2);
  dem::Particles boulders = run.body.boulders;
  reshape::spin_up(boulders, spin_rate * spin_axis(p));
  dem::SimulationConfig config;
  config.dt_s = p.real("dt") > 0 ? p.real("dt") : run.contacts.dt_s;
  config.skin_m = p.real("skin");
  config.overlap_limit_fraction = p.real("overlap_limit");
  config.rolling_model = dem::rolling_model_from_name(p.text("rolling_model"));
  config.tangential_spring_turns = p.flag("spring_turns");
  dem::SelfGravityOptions gravity;
  gravity.g_m3_kg_s2 = gravitational_constant_m3_kg_s2;
  gravity.method = dem::gravity_method_from_name(p.text("gravity"));
  gravity.opening_angle = p.real("opening_angle");
  gravity.refresh_interval = static_cast<int>(p.integer("gravity_refresh"));
  spdlog::info("{} boulders, {}: k_n {:.3g} kg/s^2 (x{:.3g}), t_c {:.3g} s, dt {:.3g} s, surface gravity {:.3g} m/s^2",
               boulders.size(), run.contacts.material.name, run.contacts.material.k_n_kg_s2,
               run.contacts.stiffness_scale, run.contacts.contact_duration_s, config.dt_s,
               run.contacts.surface_gravity_m_s2);
  Progress settling(ctx.spec.executable() + " settling", p.real("settle_damped") + p.real("settle_max"));
  const std::vector<double> radii = boulders.radius_m;
  // Phase 1: damped settling (restitution settle_restitution), exported exactly into phase 2.
  dem::Material damped = run.contacts.material;
  damped.eps_n = std::min(damped.eps_n, p.real("settle_restitution"));
  dem::Simulation first(std::move(boulders), {damped}, config);
  auto first_gravity = std::make_unique<dem::SelfGravity>(radii, gravity);
  const dem::SelfGravity& first_gravity_term = *first_gravity;
  first.add_force_term(std::move(first_gravity));
  if (p.real("settle_damped") > 0 && damped.eps_n < run.contacts.material.eps_n)
    run.settled =
        reshape::settle(first, {p.real("settle_damped"), p.real("settle_damped"), p.real("settle_check"), 0.0, 3},
                        [&](double t) { settling.update(t); });
  dem::Particles current = first.particles();
  const dem::RestartState state = first.export_state();
  // Phase 2: the material's own constants, until sigma is steady; then the encounter in the same scene.
  dem::Simulation sim(std::move(current), {run.contacts.material}, config);
  auto own_gravity = std::make_unique<dem::SelfGravity>(radii, gravity);
  const dem::SelfGravity& gravity_term = *own_gravity;
  sim.add_force_term(std::move(own_gravity));
  const double planet_r = p.real("planet_radius");
  auto tide_term = std::make_unique<reshape::PlanetTide>(p.real("planet_gm"), p.real("perigee_distance") * planet_r,
                                                         p.real("perigee_speed"));
  reshape::PlanetTide& tide = *tide_term;
  sim.add_force_term(std::move(tide_term));
  if (first.step_count() > 0) sim.import_state(state);
  const double damped_s = sim.time_s();
  const auto settling_progress = [&](double t) { settling.update(damped_s + t); };
  if (p.text("settle_rule") == "rest") {
    const reshape::QuietResult quiet =
        reshape::settle_quietly(sim,
                                {p.real("settle_damping_time"), 10, p.real("settle_energy"), p.real("settle_hold"),
                                 p.real("settle_max"), p.real("settle_check")},
                                settling_progress);
    reshape::SettleResult own;
    own.samples = quiet.samples, own.steady = quiet.settled;
    own.angular_momentum_drift_relative = quiet.angular_momentum_drift_relative;
    run.settled = merge(run.settled, own);
    spdlog::info("at rest: {} after {:.0f} s damped, held {:.0f} s, internal / rotational kinetic energy {:.2e}",
                 quiet.settled ? "yes" : "NO", quiet.damped_s, quiet.held_s, quiet.energy_ratio);
  } else {
    const reshape::SettleResult own = reshape::settle(
        sim, {p.real("settle_min"), p.real("settle_max"), p.real("settle_check"), p.real("settle_tolerance"), 3},
        settling_progress);
    run.settled = merge(run.settled, own);
  }
  settling.finish(sim.time_s());
  const reshape::PileState settled = reshape::pile_state(sim.particles());
  run.settled_semi_axes = reshape::equivalent_semi_axes_m(settled.principal_moments_kg_m2, settled.mass_kg);
  const Vec3 built_axes =
      reshape::equivalent_semi_axes_m(run.settled.samples.front().principal_moments_kg_m2, settled.mass_kg);
  const Eigen::Vector2d change = (ratios(run.settled_semi_axes).array() / ratios(built_axes).array() - 1).abs();
  run.holds_shape = change.maxCoeff() <= p.real("shape_tolerance");
  run.message = fmt::format(
      "settled {:.0f} s ({}), sigma {:.4f} -> {:.4f}, axis ratios a/c {:.3f} -> {:.3f}, b/c {:.3f} -> {:.3f}: {}",
      sim.time_s(), run.settled.steady ? "steady" : "NOT steady by settle_max", run.body.sigma, settled.shape_factor,
      ratios(built_axes)(0), ratios(run.settled_semi_axes)(0), ratios(built_axes)(1), ratios(run.settled_semi_axes)(1),
      run.holds_shape ? "holds its shape" : "does NOT hold the ellipsoid's shape (collapses)");
  spdlog::log(run.holds_shape && run.settled.steady ? spdlog::level::info : spdlog::level::warn, "{}", run.message);

  const body::KeplerOrbit& orbit = tide.orbit();
  run.orbit_start_s = -orbit.time_to_distance_s(p.real("start_distance") * planet_r);
  run.orbit_end_s = orbit.time_to_distance_s(p.real("end_distance") * planet_r);
  if (run.holds_shape || p.flag("encounter_if_collapsed")) {
    const Quat attitude = body::perigee_attitude(body::fiducial_geometry(static_cast<int>(p.integer("trajectory"))));
    body::FlybyConfig rigid_orbit;
    rigid_orbit.perigee_distance_m = p.real("perigee_distance") * planet_r;
    rigid_orbit.perigee_speed_m_s = p.real("perigee_speed");
    rigid_orbit.start_distance_m = p.real("start_distance") * planet_r;
    rigid_orbit.end_distance_m = p.real("end_distance") * planet_r;
    rigid_orbit.perigee_attitude = attitude;
    run.sim_to_spc = reshape::rigid_start_orientation(sim.particles(), rigid_orbit, p.real("planet_gm"));
    if (!p.flag("no_flyby"))
      run.rigid = reshape::rigid_companion(sim.particles(), run.sim_to_spc, orbit, p.real("planet_gm"),
                                           run.orbit_start_s, run.orbit_end_s, attitude, rigid_orbit.rtol);
    Progress flying(ctx.spec.executable() + " encounter", run.orbit_end_s - run.orbit_start_s);
    run.encounter = reshape::encounter(
        sim, tide, {run.orbit_start_s, run.orbit_end_s, p.real("sample_interval"), run.sim_to_spc, !p.flag("no_flyby")},
        [&](double t) { flying.update(t); });
    flying.finish(run.orbit_end_s - run.orbit_start_s);
    run.encountered = true;
  } else {
    spdlog::warn("encounter skipped: the pile does not hold its shape (encounter_if_collapsed=true runs it anyway)");
  }
  run.steps = sim.step_count();
  run.gravity_prediction_error =
      std::max(first_gravity_term.max_prediction_error(), gravity_term.max_prediction_error());
  write_output(ctx, run, sim);
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
