// tidepile-sandpile: the settled sandpile the local simulations start from (paper §2.1, Fig. 1):
// grains from a truncated power law, a rigid rough floor, a funnel pour under uniform gravity,
// settling until the kinetic energy is near zero; writes sandpile.h5 and its XDMF sidecar.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>

#include "tidepile/artifact/writer.hpp"
#include "tidepile/artifact/xdmf.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/default_scene.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/machine.hpp"
#include "tidepile/core/progress.hpp"
#include "tidepile/dem/timestep.hpp"
#include "tidepile/granular/build_checkpoint.hpp"
#include "tidepile/granular/layout.hpp"
#include "tidepile/granular/pile_metrics.hpp"
#include "tidepile/granular/sandpile.hpp"
#include "tidepile/restart/restart_state.hpp"

using namespace tidepile;
namespace fs = std::filesystem;

namespace {

constexpr double deg_per_rad = 180.0 / std::numbers::pi;

cli::StageSpec make_spec() {
  namespace scene = default_scene;
  const dem::Material& custom = dem::material_by_name("glass_beads");
  cli::ParamTable t;
  t.choice("material", "glass_beads", {"gravel", "glass_beads", "smooth", "custom"},
           "soft-sphere material: a SPEC §3 preset (paper Table 1), or 'custom' from the custom_* parameters")
      .real("custom_mu_s", "1", custom.mu_s, "static friction (material=custom)", cli::non_negative())
      .real("custom_mu_r", "1", custom.mu_r, "rolling friction (material=custom)", cli::non_negative())
      .real("custom_mu_t", "1", custom.mu_t, "twisting friction (material=custom)", cli::non_negative())
      .real("custom_eps_n", "1", custom.eps_n, "normal restitution (material=custom)", {0.0, 1.0, true, false})
      .real("custom_eps_t", "1", custom.eps_t, "tangential restitution (material=custom)", {0.0, 1.0, true, false})
      .real("custom_k_n", "kg/s^2", custom.k_n_kg_s2, "normal spring constant (material=custom)", cli::positive())
      .real("custom_k_t", "kg/s^2", custom.k_t_kg_s2, "tangential spring constant (material=custom)", cli::positive())
      .choice("ground_material", "gravel", {"gravel", "glass_beads", "smooth"},
              "floor plane beyond the rough disk, and the floor spheres when floor_material=ground")
      .choice("floor_material", "ground", {"pile", "ground"},
              "material of the rigid floor spheres: the pile's own, or ground_material")
      .integer("free_grains", "1", scene::sandpile_free_grains, "number of free grains poured", cli::at_least(1))
      .real("radius_mean", "m", scene::grain_radius_mean_m,
            "mean grain radius (the power-law exponent is solved for it)", cli::positive())
      .real("radius_min", "m", scene::grain_radius_min_m, "smallest grain radius", cli::positive())
      .real("radius_max", "m", scene::grain_radius_max_m, "largest grain radius", cli::positive())
      .real("density", "kg/m^3", scene::grain_density_kg_m3, "grain density (free grains and floor)", cli::positive())
      .real("gravity", "m/s^2", scene::surface_gravity_m_s2, "magnitude of the uniform gravity, along -z",
            cli::positive())
      .integer("seed", "1", 1, "seed of the radii and of the release-site jitter (xoshiro256**)", cli::non_negative())
      .real("floor_radius", "m", scene::sandpile_floor_radius_m, "radius of the rough floor disk", cli::positive())
      .real("outlet_height", "m", scene::sandpile_funnel_outlet_height_m, "funnel outlet above the floor plane",
            cli::positive())
      .real("outlet_radius", "m", scene::sandpile_funnel_outlet_radius_m, "funnel outlet radius", cli::positive())
      .real("top_radius", "m", scene::sandpile_funnel_top_radius_m, "funnel top (= hopper) radius", cli::positive())
      .real("cone_height", "m", scene::sandpile_funnel_cone_height_m, "funnel cone length", cli::positive())
      .real("lattice_gap", "1", 0.1, "release-site lattice spacing = 2 radius_max (1 + lattice_gap)",
            {0.0, 2.0, true, false})
      .integer("release_layers", "1", 3,
               "lattice layers at the bottom of the funnel that parked grains are released into (metered pour)",
               cli::at_least(1))
      .real("lift_stall_time", "s", 10.0,
            "the funnel is lifted when no grain was released or left it for this long and the pile top is within a "
            "release-lattice spacing of the outlet (the pile has reached it)",
            cli::positive())
      .real("pour_stall_time", "s", 40.0,
            "no grain released or leaving the funnel for this long with the pile below the outlet means an arch: the "
            "funnel is removed if every grain is released, else it is an error",
            cli::positive())
      .real("funnel_lift_step", "m", 0.04,
            "how far the funnel (with its contents and the parked grains) is lifted each time the pile reaches it",
            cli::positive())
      .real("settle_kinetic_energy", "J", 1e-10, "settled: translational kinetic energy per free grain below this ...",
            cli::positive())
      .real("hold_time", "s", 10.0, "... at every check for this long", cli::non_negative())
      .real("check_interval", "s", 0.5, "interval of the settling checks and of the kinetic-energy history",
            cli::positive())
      .real("max_time", "s", 6000.0, "a pile not settled by this simulated time is an error (exit 2)", cli::positive())
      .real("checkpoint_interval", "s", 300.0, "wall time between checkpoints (<out>.checkpoint.h5)", cli::positive())
      .real("dt", "s", 0.0, "time step; 0: t_c / samples_per_contact (dem::analyse_contacts)", cli::non_negative())
      .real("samples_per_contact", "1", 30.0, "steps per contact duration when dt = 0 (SRM12 eq. 39)",
            cli::at_least(10))
      .real("skin", "m", 0.003, "Verlet skin", cli::positive())
      .real("overlap_limit", "1", 0.05, "stop when an overlap exceeds this fraction of the smaller radius",
            {0.0, 0.5, true, false})
      .real("critical_speed", "m/s", scene::critical_speed_m_s,
            "speeds (and spins x radius) below it are zeroed when decelerating (paper §3.3); 0: off",
            cli::non_negative())
      .real_list("slope_fit_band", "1", {0.2, 0.8},
                 "surface grains whose top lies within this fraction of the pile height enter the cone fit",
                 cli::closed(0.0, 1.0));
  return {
      "sandpile",
      "Sandpile on a rigid rough floor: funnel pour and settling under uniform gravity (paper §2.1, Fig. 1)",
      "Draws grain radii from a truncated power law (exponent solved for the mean), packs a rigid monolayer "
      "disk of the same sizes on the floor plane, meters the free grains (parked above) into the clear release "
      "sites at the bottom of a funnel above the floor centre, pours them under uniform gravity, lifts the "
      "funnel each time the pile has grown up to its outlet, removes it once every grain is released and it has "
      "drained, and settles the pile until its kinetic energy per grain stays below a threshold for a hold time. "
      "Writes every grain, the material, gravity, floor, the kinetic-energy and energy-ledger history and the pile's "
      "height, base radius, slope angle, coordination number and largest overlap (docs/sandpile.md).",
      std::move(t),
      {},
      &granular::sandpile_layout(),
      "sandpile.h5",
      {{"--resume", "", "Continue from <out>.checkpoint.h5 if it exists (same parameters and inputs)", true}}};
}

dem::Material material_from(const cli::Params& p) {
  p.require_selected(
      {"custom_mu_s", "custom_mu_r", "custom_mu_t", "custom_eps_n", "custom_eps_t", "custom_k_n", "custom_k_t"},
      "material", "custom");
  if (p.text("material") != "custom") return dem::material_by_name(p.text("material"));
  return {"custom",
          p.real("custom_mu_s"),
          p.real("custom_mu_r"),
          p.real("custom_mu_t"),
          p.real("custom_eps_n"),
          p.real("custom_eps_t"),
          p.real("custom_k_n"),
          p.real("custom_k_t")};
}

granular::SandpileConfig config_from(const cli::Params& p) {
  granular::SandpileConfig c;
  c.material = material_from(p);
  c.ground_material = dem::material_by_name(p.text("ground_material"));
  c.floor_of_ground_material = p.text("floor_material") == "ground";
  c.radii = granular::power_law_with_mean(p.real("radius_min"), p.real("radius_max"), p.real("radius_mean"));
  c.density_kg_m3 = p.real("density");
  c.gravity_m_s2 = p.real("gravity");
  c.free_grains = static_cast<std::size_t>(p.integer("free_grains"));
  c.floor_radius_m = p.real("floor_radius");
  c.funnel = {p.real("outlet_height"), p.real("outlet_radius"), p.real("top_radius"), p.real("cone_height"), 0.0};
  if (c.funnel.top_radius_m < c.funnel.outlet_radius_m)
    throw InputError(InputProblem{"parameters", "top_radius", cli::value_text(c.funnel.top_radius_m),
                                  ">= outlet_radius (" + cli::value_text(c.funnel.outlet_radius_m) + ")"});
  if (c.funnel.outlet_radius_m < 2.0 * c.radii.max_m)
    throw InputError(InputProblem{"parameters", "outlet_radius", cli::value_text(c.funnel.outlet_radius_m),
                                  ">= 2 radius_max, so that grains can leave the funnel"});
  c.lattice_gap = p.real("lattice_gap");
  c.release_layers = static_cast<int>(p.integer("release_layers"));
  c.lift_stall_time_s = p.real("lift_stall_time");
  c.pour_stall_time_s = p.real("pour_stall_time");
  c.funnel_lift_step_m = p.real("funnel_lift_step");
  c.settle = {p.real("settle_kinetic_energy"), p.real("hold_time"), p.real("check_interval"), p.real("max_time")};
  c.skin_m = p.real("skin");
  c.overlap_limit_fraction = p.real("overlap_limit");
  if (p.real("critical_speed") > 0) c.critical_speed_m_s = p.real("critical_speed");
  c.seed = static_cast<std::uint64_t>(p.integer("seed"));
  return c;
}

/// Picks (dt = 0) or checks the time step with the same analysis tidepile-params reports: the
/// impact speed is that of a free fall from the top of the filled hopper.
dem::ContactReport choose_time_step(granular::SandpileConfig& c, const cli::Params& p) {
  const granular::Funnel funnel = granular::filled_funnel(c);
  const double drop_m = funnel.outlet_height_m + funnel.cone_height_m + funnel.hopper_height_m;
  const dem::GrainScale scale{c.material,
                              c.radii.min_m,
                              c.radii.max_m,
                              c.density_kg_m3,
                              c.gravity_m_s2,
                              std::sqrt(2.0 * c.gravity_m_s2 * drop_m),
                              drop_m,
                              0.6,
                              p.real("samples_per_contact")};
  const dem::ContactReport report = dem::analyse_contacts(scale);
  c.dt_s = p.real("dt") > 0 ? p.real("dt") : report.dt_recommended_s;
  const auto problems = dem::check_timestep(report, c.dt_s, c.overlap_limit_fraction);
  if (!problems.empty()) {
    std::string all;
    for (const auto& problem : problems) all += (all.empty() ? "" : "; ") + problem;
    throw InputError(InputProblem{"parameters", "dt", cli::value_text(c.dt_s), "a consistent time step: " + all});
  }
  spdlog::info("time step {:.4e} s (t_c = {:.4e} s, leapfrog limit {:.4e} s), impact overlap {:.2f}% of a radius",
               c.dt_s, report.contact_duration_s, report.dt_stability_s, 100.0 * report.overlap_impact);
  return report;
}

/// The settled pile's pair springs by stable ids, for a later run to start loaded.
void write_contacts(artifact::Writer& w, const dem::RestartState& c) {
  w.write("/contacts/id_p", to_id_vector(c.pair_id_p));
  w.write("/contacts/id_q", to_id_vector(c.pair_id_q));
  w.write("/contacts/tangential_spring", c.pair_tangential_spring_m);
  w.write("/contacts/rolling_spring", c.pair_rolling_spring_rad);
}

void write_grains(artifact::Writer& w, const dem::Particles& g) {
  const auto n = static_cast<Eigen::Index>(g.size());
  MatN3 position(n, 3), velocity(n, 3), spin(n, 3);
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> fixed(n);
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> id(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    position.row(i) = g.position_m[k].transpose();
    velocity.row(i) = g.velocity_m_s[k].transpose();
    spin.row(i) = g.spin_rad_s[k].transpose();
    fixed(i) = g.fixed[k];
    id(i) = g.id[k];
  }
  w.write("/grains/position", position);
  w.write("/grains/velocity", velocity);
  w.write("/grains/spin", spin);
  w.write("/grains/radius", g.radius_m);
  w.write("/grains/mass", g.mass_kg);
  w.write("/grains/inertia", g.inertia_kg_m2);
  w.write("/grains/fixed", fixed);
  w.write("/grains/id", id);
}

void write_material(artifact::Writer& w, const dem::Material& m, const dem::Material& ground, bool floor_of_ground,
                    double density_kg_m3) {
  w.write_string("/material/name", m.name);
  w.write_string("/material/ground", ground.name);
  w.write_string("/material/floor", floor_of_ground ? "ground" : "pile");
  w.write_scalar("/material/mu_s", m.mu_s);
  w.write_scalar("/material/mu_r", m.mu_r);
  w.write_scalar("/material/mu_t", m.mu_t);
  w.write_scalar("/material/eps_n", m.eps_n);
  w.write_scalar("/material/eps_t", m.eps_t);
  w.write_scalar("/material/k_n", m.k_n_kg_s2);
  w.write_scalar("/material/k_t", m.k_t_kg_s2);
  w.write_scalar("/material/density", density_kg_m3);
}

void write_build(artifact::Writer& w, const granular::Sandpile& pile, const granular::SandpileConfig& c,
                 const dem::ContactReport& report) {
  const auto samples = static_cast<Eigen::Index>(pile.history.size());
  VecX time(samples), kinetic(samples), translational(samples), drift(samples), dissipated(samples), work(samples);
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 1> phase(samples);
  for (Eigen::Index k = 0; k < samples; ++k) {
    const auto& h = pile.history[static_cast<std::size_t>(k)];
    time(k) = h.time_s;
    kinetic(k) = h.kinetic_J;
    translational(k) = h.kinetic_translational_J;
    drift(k) = h.ledger_drift_J;
    dissipated(k) = h.dissipated_J;
    work(k) = h.external_work_J;
    phase(k) = h.phase;
  }
  w.write("/build/time", time);
  w.write("/build/kinetic_energy", kinetic);
  w.write("/build/kinetic_energy_translational", translational);
  w.write("/build/ledger_drift", drift);
  w.write("/build/dissipated", dissipated);
  w.write("/build/external_work", work);
  w.write("/build/phase", phase);
  w.write_scalar("/build/dt", c.dt_s);
  w.write_scalar("/build/contact_duration", report.contact_duration_s);
  w.write("/build/steps", Eigen::Matrix<std::int64_t, 1, 1>(pile.steps));
  w.write_string("/build/pour_end", pile.pour_end);
  w.write_scalar("/build/pour_end_time", pile.pour_end_time_s);
  w.write_scalar("/build/released_through_funnel", static_cast<double>(pile.released_through_funnel));
  w.write_scalar("/build/last_release_time", pile.last_release_time_s);
  w.write_scalar("/build/releases", static_cast<double>(pile.releases));
  w.write_scalar("/build/energy_balance_error", pile.energy_balance_error_J);
  w.write_scalar("/build/energy_turnover", pile.energy_turnover_J);
  w.write_scalar("/build/settled_time", pile.settled_time_s);
  w.write_scalar("/build/funnel_lifts", static_cast<double>(pile.funnel_lifts));
  w.write_scalar("/build/funnel/initial_outlet_height", c.funnel.outlet_height_m);
  w.write_scalar("/build/funnel/lift_step", c.funnel_lift_step_m);
  w.write_scalar("/build/funnel/outlet_height", pile.funnel.outlet_height_m);
  w.write_scalar("/build/funnel/outlet_radius", pile.funnel.outlet_radius_m);
  w.write_scalar("/build/funnel/top_radius", pile.funnel.top_radius_m);
  w.write_scalar("/build/funnel/cone_height", pile.funnel.cone_height_m);
  w.write_scalar("/build/funnel/hopper_height", pile.funnel.hopper_height_m);
}

void write_summary(artifact::Writer& w, const granular::Sandpile& pile, const granular::PileMetrics& m,
                   double solid_fraction, std::size_t free_grains) {
  w.write_scalar("/summary/free_grains", static_cast<double>(free_grains));
  w.write_scalar("/summary/floor_grains", static_cast<double>(pile.floor.centre_m.size()));
  w.write_scalar("/summary/height", m.height_m);
  w.write_scalar("/summary/base_radius", m.base_radius_m);
  w.write_scalar("/summary/cone_base_radius", m.cone_base_radius_m);
  w.write_scalar("/summary/slope_angle_deg", m.slope_angle_rad * deg_per_rad);
  w.write_scalar("/summary/slope_angle_stderr_deg", m.slope_angle_stderr_rad * deg_per_rad);
  w.write_scalar("/summary/surface_grains", static_cast<double>(m.surface_grains));
  w.write_scalar("/summary/fitted_grains", static_cast<double>(m.fitted_grains));
  w.write_scalar("/summary/coordination_number", m.coordination_number);
  w.write_scalar("/summary/solid_fraction", solid_fraction);
  w.write_scalar("/summary/max_overlap_fraction", m.max_overlap_fraction);
  w.write_scalar("/summary/max_distance_from_centre", m.max_distance_from_centre_m);
  w.write_scalar("/summary/kinetic_energy_per_grain", pile.final_kinetic_per_grain_J);
  w.write_scalar("/summary/settled_time", pile.settled_time_s);
}

/// A grain count no machine of this size holds is refused before anything is allocated (it ended
/// in std::bad_alloc, or under AddressSanitizer in an abort).
void check_fits_in_memory(std::size_t free_grains) {
  // the least a grain takes: the engine's position, velocity, spin, force and torque (15 doubles)
  // and its radius, mass and moment of inertia (3); the build and its contacts hold more
  constexpr double least_bytes_per_grain = 18 * sizeof(double);
  const auto memory = physical_memory_bytes();
  if (!memory || static_cast<double>(free_grains) * least_bytes_per_grain <= *memory) return;
  throw InputError(InputProblem{
      "parameters", "free_grains", std::to_string(free_grains),
      fmt::format("at most {:.3g} on this machine ({:.1f} GiB of memory; a grain takes at least {:.0f} bytes)",
                  *memory / least_bytes_per_grain, *memory / (1 << 30), least_bytes_per_grain)});
}

void run(cli::StageContext& ctx) {
  const cli::Params& p = ctx.params;
  granular::SandpileConfig c = config_from(p);
  spdlog::info("{}: {} grains of {}, radii in [{}, {}] m, power-law exponent {:.6f} for mean {} m",
               ctx.spec.executable(), c.free_grains, c.material.name, c.radii.min_m, c.radii.max_m, c.radii.exponent,
               p.real("radius_mean"));
  const dem::ContactReport report = choose_time_step(c, p);

  // Checked before the build, not after it.
  check_fits_in_memory(c.free_grains);
  const auto& band = p.real_list("slope_fit_band");
  if (band.size() != 2 || band[0] >= band[1])
    throw InputError(InputProblem{"parameters", "slope_fit_band", cli::value_text(band), "[low, high], low < high"});
  Progress progress("sandpile build (ETA against max_time)", c.settle.max_time_s);
  std::string last_phase;
  const auto report_progress = [&](double t, const char* phase, double kinetic_per_grain_J) {
    if (phase != last_phase) spdlog::info("{} phase from t = {:.1f} s", phase, t);
    last_phase = phase;
    spdlog::debug("t = {:.1f} s: kinetic energy per grain {:.3e} J", t, kinetic_per_grain_J);
    progress.update(t);
  };
  const fs::path checkpoint_file = restart::checkpoint_path(ctx.output);
  granular::BuildCheckpoints checkpoints{p.real("checkpoint_interval"), [&](const granular::BuildCheckpoint& k) {
                                           granular::write_build_checkpoint(checkpoint_file, k, ctx.checkpoint_stamp());
                                         }};
  std::optional<granular::BuildCheckpoint> resumed;
  if (ctx.extra.count("--resume") && fs::exists(checkpoint_file)) {
    auto [checkpoint, stamp] = granular::read_build_checkpoint(checkpoint_file);
    progress.resume(ctx.resume(stamp, checkpoint_file), checkpoint.state.step * c.dt_s);
    resumed = std::move(checkpoint);
    checkpoints.resume_from = &*resumed;
    spdlog::info("resuming at t = {:.1f} s ({} of {} grains released)", resumed->state.step * c.dt_s,
                 resumed->next_parked, c.free_grains);
  }
  const granular::Sandpile pile = granular::build_sandpile(c, report_progress, checkpoints);
  progress.finish(pile.settled_time_s);
  const granular::PileMetrics m = granular::measure_pile(pile.particles, pile.floor.mean_top_m(), {band[0], band[1]});
  const double solid = granular::core_solid_fraction(pile.particles, m, pile.floor.mean_top_m());
  spdlog::info(
      "pile: height {:.4f} m, base radius {:.4f} m, theta_S {:.2f} +- {:.2f} deg, coordination {:.2f}, "
      "solid fraction {:.3f}, largest overlap {:.3f}% ; pour ended at {:.1f} s ({}), settled at {:.1f} s, {} steps",
      m.height_m, m.base_radius_m, m.slope_angle_rad * deg_per_rad, m.slope_angle_stderr_rad * deg_per_rad,
      m.coordination_number, solid, 100.0 * m.max_overlap_fraction, pile.pour_end_time_s, pile.pour_end,
      pile.settled_time_s, pile.steps);

  artifact::Writer w(ctx.output, granular::sandpile_layout());
  // stored in the order the engine runs fastest in (ids keep the release order)
  write_grains(w, dem::reordered(pile.particles, dem::engine_order(pile.particles)));
  write_contacts(w, pile.contacts);
  write_material(w, c.material, c.ground_material, c.floor_of_ground_material, c.density_kg_m3);
  w.write("/gravity", Vec3(0, 0, -c.gravity_m_s2));
  w.write_scalar("/radii/min", c.radii.min_m);
  w.write_scalar("/radii/max", c.radii.max_m);
  w.write_scalar("/radii/mean", c.radii.mean_m());
  w.write_scalar("/radii/exponent", c.radii.exponent);
  w.write("/radii/seed", Eigen::Matrix<std::int64_t, 1, 1>(static_cast<std::int64_t>(c.seed)));
  w.write("/floor/plane_point", Vec3(Vec3::Zero()));
  w.write("/floor/plane_normal", Vec3(Vec3::UnitZ()));
  w.write_scalar("/floor/disk_radius", pile.floor.disk_radius_m);
  w.write("/floor/sphere_count",
          Eigen::Matrix<std::int64_t, 1, 1>(static_cast<std::int64_t>(pile.floor.centre_m.size())));
  w.write_scalar("/floor/coverage", pile.floor.coverage);
  w.write_scalar("/floor/mean_top", pile.floor.mean_top_m());
  write_build(w, pile, c, report);
  write_summary(w, pile, m, solid, c.free_grains);
  const double relative_balance = pile.energy_balance_error_J / std::max(pile.energy_turnover_J, 1e-300);
  w.commit(ctx.provenance({
      {"energy_balance_relative", relative_balance, "1",
       "|drift of kinetic + springs + dissipated - external work| over the build / (kinetic + dissipated + |external "
       "work|)"},
      {"funnel_removal_energy", pile.funnel_removal_energy_J, "J",
       "spring energy of the funnel-wall contacts dropped when the funnel was removed"},
      {"funnel_lift_energy", pile.funnel_lift_energy_J, "J",
       "ledger change summed over the funnel's lifts (springs of the dropped contacts of the grains lifted with it)"},
      {"release_energy", pile.release_energy_J, "J",
       "ledger change summed over the releases of parked grains (0 unless a parked grain was in contact)"},
      {"max_overlap_fraction", m.max_overlap_fraction, "1", "largest overlap / smaller radius in the settled pile"},
      {"slope_angle_stderr", m.slope_angle_stderr_rad * deg_per_rad, "deg", "standard error of the cone-fit slope"},
      {"kinetic_energy_per_grain", pile.final_kinetic_per_grain_J, "J",
       "residual translational kinetic energy per free grain"},
  }));
  artifact::write_xdmf(std::filesystem::path(ctx.output).replace_extension(".xdmf"), ctx.output,
                       static_cast<long long>(pile.particles.size()),
                       {{pile.settled_time_s,
                         "/grains/position",
                         {{"radius", "/grains/radius", 1, artifact::DType::f64},
                          {"fixed", "/grains/fixed", 1, artifact::DType::u8},
                          {"id", "/grains/id", 1, artifact::DType::i64},
                          {"velocity", "/grains/velocity", 3, artifact::DType::f64}}}});
  fs::remove(checkpoint_file);
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
