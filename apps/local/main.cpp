// tidepile-local: stage two of the paper's method (§3.3) — a sandpile in the LOC frame of a
// surface site, driven through the encounter by the forcing recorded there.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/artifact/xdmf.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/default_scene.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/version.hpp"
#include "tidepile/dem/timestep.hpp"
#include "tidepile/frames/forcing.hpp"
#include "tidepile/frames/forcing_artifact.hpp"
#include "tidepile/frames/local_frame_force.hpp"
#include "tidepile/granular/layout.hpp"
#include "tidepile/granular/sandpile.hpp"
#include "tidepile/local/checkpoint.hpp"
#include "tidepile/local/local_artifact.hpp"
#include "tidepile/local/local_run.hpp"
#include "tidepile/local/quiet_start.hpp"
#include "tidepile/restart/restart_state.hpp"

using namespace tidepile;
namespace fs = std::filesystem;

namespace {

cli::StageSpec make_spec() {
  cli::ParamTable t;
  t.text("site", "p_y", "site of forcing.h5 to drive the pile with (its group name: p_y, mp_x, lat_20_lon_m30, ...)")
      .choice("form", "full", {"full", "uniform"},
              "full: paper Eq. 5 at each grain's l + r with Coriolis; uniform: F_E at the site (paper Eq. 7)")
      .flag("self_gravity", true, "asteroid's gravity F_A (with its gradient in the full form)")
      .flag("tidal", true, "tidal acceleration F_P - d2R_C/dt2")
      .flag("centrifugal", true, "centrifugal acceleration -w x (w x p)")
      .flag("ltif", true, "librational transport inertia force -(dw/dt) x p")
      .flag("coriolis", true, "Coriolis acceleration -2 w x v (full form only)")
      .real("start_distance", "planet_radius", 18.0, "window start: planet distance inbound", cli::positive())
      .real("end_distance", "planet_radius", 18.0, "window end: planet distance outbound", cli::positive())
      .real("planet_radius", "m", default_scene::planet_radius_m, "unit of the distances above", cli::positive())
      .real("hold", "s", 1500.0,
            "re-equilibration under the forcing at the window start, before the window (the default gravel pile "
            "relaxes for ~1000 s: docs/local.md)",
            cli::non_negative())
      .real("quiet_damping", "1/s", 0.0,
            "quiet start: before the hold, the pile is damped (free velocities and spins decay as exp(-rate t)) "
            "under the forcing at the window start until its kinetic energy is at most quiet_kinetic_energy; "
            "0: none, the hold starts from the build's state",
            cli::non_negative())
      .real("quiet_kinetic_energy", "J", 1e-14,
            "the quiet start ends at this kinetic energy of the free grains (the paper's gravel pile: ~1e-14 J, §3.3)",
            cli::positive())
      .real("quiet_max_time", "s", 3000.0,
            "a pile not that quiet after this much damped time cannot settle: exit 2 with the energy it reached",
            cli::positive())
      .real("quiet_grain_kinetic_energy", "J", 0.0,
            "grain quiescence in the quiet start: a grain at most this loud at every look for 3 s is held still "
            "while the loud grains and two rings of their neighbours are damped and integrated (at most a quarter "
            "of the pile; docs/local.md); 0: off, the whole pile is damped",
            cli::non_negative())
      .real("quiescence_kinetic_energy", "J", 0.0,
            "quiescence: a pile whose kinetic energy stayed at most this for sleep_after sleeps (its steps are "
            "skipped) until the effective gravity at the site changes by wake_change; 0: off, every step is "
            "integrated",
            cli::non_negative())
      .real("wake_change", "1", 1e-4,
            "relative change of the effective gravity at the site since the pile fell asleep (or grain "
            "quiescence froze grains) that wakes it",
            cli::positive())
      .real("nap_wake_change", "1", 0.0,
            "quiescence: a nap of the whole pile ends at this relative change of the effective gravity instead; "
            "a moving set's frozen grains still thaw at wake_change (docs/local.md); 0: wake_change",
            cli::non_negative())
      .real("sleep_after", "s", 3.0,
            "quiescence: the pile (or a grain) must stay that quiet at every look (each 1024 steps) for this long "
            "before it counts as at rest",
            cli::positive())
      .real("grain_kinetic_energy", "J", 0.0,
            "quiescence: a grain whose kinetic energy is above this is loud: the settle spares it, and with "
            "grain_quiescence it and two rings of its neighbours are integrated while the rest is held; 0: "
            "quiescence_kinetic_energy / free grains",
            cli::non_negative())
      .real("wake_damping", "1/s", 0.0,
            "quiescence's settle: in the first look after the pile wakes (or its frozen grains thaw), the grains "
            "that stood still are damped at this rate so that they take up the forcing they slept through without "
            "ringing; 0: no settle",
            cli::non_negative())
      .flag("grain_quiescence", false,
            "quiescence of grains: when the motion sits in a few grains, those and two rings of their neighbours "
            "are integrated alone and the rest of the pile is held still (springs kept) until the motion reaches "
            "the rim or the forcing changes by wake_change (needs quiescence_kinetic_energy > 0)")
      .flag("keep_free_spins", false,
            "quiescence: the spins no contact acts on or feels (a grain's whole spin when its contacts are all "
            "frictionless, its spin about its one frictional contact's normal: mu_t = 0) stay out of the kinetic "
            "energies it compares and are kept through naps and holds, as the exact run keeps them (docs/local.md, "
            "\"Free spins\"); false: every spin counts, and a nap zeroes it (needs quiescence_kinetic_energy > 0)")
      .real("grain_quiescence_fraction", "1", 0.25,
            "grain quiescence: a moving set (loud grains and their rings) larger than this fraction of the free "
            "grains is integrated in the whole scene instead",
            {0.0, 1.0, true, false})
      .flag("no_flyby", false, "reference run: the forcing held at its start value for the same duration")
      .flag("loaded_contacts", true,
            "start the contacts with the build's springs (sandpile.h5 /contacts) instead of unloaded ones, so the "
            "pile does not slump on a cold start")
      .flag("start_at_rest", true,
            "place the pile at rest: drop the residual velocities and spins of the build (among them free "
            "twists about a single contact, which mu_t = 0 never damps)")
      .real("critical_speed", "m/s", default_scene::critical_speed_m_s,
            "speeds (and spins x radius) below it are zeroed when decelerating (paper §3.3); 0: off",
            cli::non_negative())
      .choice("rolling_model", "srm12_held", {std::begin(dem::rolling_model_names), std::end(dem::rolling_model_names)},
              dem::rolling_model_help)
      .real("dt", "s", 0.0, "time step; 0: t_c / samples_per_contact (dem::analyse_contacts)", cli::non_negative())
      .real("samples_per_contact", "1", 30.0, "steps per contact duration when dt = 0", cli::at_least(10))
      .real("skin", "m", 0.003, "Verlet skin", cli::positive())
      .real("overlap_limit", "1", 0.05, "stop when an overlap exceeds this fraction of the smaller radius",
            {0.0, 0.5, true, false})
      .real("energy_interval", "s", 10.0, "kinetic-energy sampling interval", cli::positive())
      .real("snapshot_interval", "s", 3600.0, "snapshot interval outside the dense window", cli::positive())
      .real("dense_snapshot_interval", "s", 120.0, "snapshot interval within the dense window", cli::positive())
      .real("dense_window", "s", 1800.0, "dense snapshots within this time either side of perigee", cli::non_negative())
      .real("checkpoint_interval", "s", 300.0, "wall time between checkpoints (<out>.checkpoint.h5)", cli::positive());
  return {"local",
          "A sandpile driven through the encounter in the local frame of a surface site",
          "Places the settled pile of sandpile.h5 in the LOC frame of one site of forcing.h5 (its down is -z of LOC), "
          "lets it re-equilibrate for `hold` under the forcing at the window start, then integrates it through the "
          "window with the equation of motion of the rotating frame (paper Eq. 5, or the uniform F_E of Eq. 7). "
          "Records kinetic energies, largest speed and planet distance at a fine cadence, snapshots (dense near "
          "perigee), the final state, the energy balance and the displacement summary. Checkpoints every "
          "checkpoint_interval of wall time; --resume continues from the last checkpoint to a bit-identical result.",
          std::move(t),
          {{"sandpile", "tidepile.sandpile", "the settled pile (tidepile-sandpile)"},
           {"forcing", "tidepile.forcing", "the forcing at the site (tidepile-forcing)"},
           {"quiet_start", "tidepile.local",
            "a local run of the same pile, forcing and parameters before step 0 (its /quiet_start/fingerprint) "
            "whose quiet start this run takes over instead of damping its own: a no-flyby reference and its flyby "
            "run, or two settings of quiescence, share one",
            false}},
          &local::local_layout(),
          "local.h5",
          {{"--resume", "", "Continue from <out>.checkpoint.h5 if it exists (same parameters and inputs)", true}}};
}

struct Pile {
  dem::Particles grains;
  dem::RestartState contacts;  ///< pair springs of the build (empty for a file without them)
  dem::Material material;
  dem::Material ground;
  double radius_min_m = 0, radius_max_m = 0, density_kg_m3 = 0;
};

/// Every value of `values` is > 0: InputError naming the dataset. (The reader has checked that the
/// per-grain datasets agree in length and hold finite values: the layout's `rows`.)
void check_positive(const fs::path& path, const std::string& name, const Eigen::VectorXd& values) {
  for (Eigen::Index i = 0; i < values.size(); ++i)
    if (!(values(i) > 0))
      throw InputError(InputProblem{path.string(), name, fmt::format("{} in row {}", values(i), i), "values > 0"});
}

Pile read_pile(const fs::path& path, bool at_rest) {
  const artifact::Reader r(path, granular::sandpile_layout());
  const Vec3 normal = r.vector("/floor/plane_normal");
  if ((normal - Vec3::UnitZ()).norm() > 1e-12)
    throw InputError(InputProblem{path.string(), "/floor/plane_normal",
                                  fmt::format("({}, {}, {})", normal.x(), normal.y(), normal.z()), "(0, 0, 1)"});
  const Vec3 floor = r.vector("/floor/plane_point");
  const auto position = r.matrix("/grains/position");
  const auto velocity = r.matrix("/grains/velocity");
  const auto spin = r.matrix("/grains/spin");
  const auto radius = r.vector("/grains/radius");
  const auto mass = r.vector("/grains/mass");
  const auto fixed = r.vector<std::uint8_t>("/grains/fixed");
  const auto id = r.vector<std::int64_t>("/grains/id");
  if ((fixed.array() == 0).count() == 0)
    throw InputError(InputProblem{path.string(), "/grains/fixed", fmt::format("no free grain of {}", fixed.size()),
                                  "a pile with at least one free grain"});
  check_positive(path, "/grains/radius", radius);
  check_positive(path, "/grains/mass", mass);
  Pile pile;
  pile.material = {r.string("/material/name"), r.scalar("/material/mu_s"),  r.scalar("/material/mu_r"),
                   r.scalar("/material/mu_t"), r.scalar("/material/eps_n"), r.scalar("/material/eps_t"),
                   r.scalar("/material/k_n"),  r.scalar("/material/k_t")};
  pile.ground = dem::material_by_name(r.string("/material/ground"));
  // the build's scene: the floor plane of the ground, the floor spheres as sandpile.h5 says
  const int floor_material =
      granular::floor_of_ground_material(r) ? granular::ground_material_index : granular::pile_material_index;
  pile.density_kg_m3 = r.scalar("/material/density");
  pile.contacts = granular::pile_contacts(r);
  pile.radius_min_m = radius.minCoeff();
  pile.radius_max_m = radius.maxCoeff();
  for (Eigen::Index i = 0; i < position.rows(); ++i) {
    // The LOC origin is the floor plane under the pile's axis: r = x − floor point.
    const std::size_t k = pile.grains.add(id(i), position.row(i).transpose() - floor, radius(i), mass(i),
                                          fixed(i) ? floor_material : granular::pile_material_index, fixed(i) != 0);
    if (!fixed(i) && !at_rest) {
      pile.grains.velocity_m_s[k] = velocity.row(i).transpose();
      pile.grains.spin_rad_s[k] = spin.row(i).transpose();
    }
  }
  return pile;
}

frames::LocalTerms terms_from(const cli::Params& p) {
  return {p.text("form") == "full", p.flag("self_gravity"), p.flag("tidal"),
          p.flag("centrifugal"),    p.flag("ltif"),         p.flag("coriolis")};
}

double time_step(const cli::Params& p, const Pile& pile, double gravity_m_s2) {
  const dem::ContactReport report =
      dem::analyse_contacts({pile.material, pile.radius_min_m, pile.radius_max_m, pile.density_kg_m3, gravity_m_s2, 0.0,
                             0.0, 0.6, p.real("samples_per_contact")});
  const double dt = p.real("dt") > 0 ? p.real("dt") : report.dt_recommended_s;
  const auto problems = dem::check_timestep(report, dt, 1.0);
  if (!problems.empty()) throw InputError(InputProblem{"parameters", "dt", fmt::format("{} s", dt), problems.front()});
  return dt;
}

/// The share of its grain-steps a quiet start integrated (1 without grain quiescence, 0 without a quiet start).
double quiet_grain_fraction(const local::QuietStartOutcome& q, const dem::Particles& grains) {
  if (q.steps == 0) return 0.0;
  const auto free = static_cast<double>(dem::free_grain_count(grains));
  return q.moving_grain_steps / (static_cast<double>(q.steps) * free);
}

void write_output(const cli::StageContext& ctx, const dem::Simulation& sim, const local::Record& record,
                  const local::Window& window, double hold_s, const frames::LocalTerms& terms, bool no_flyby,
                  const frames::SiteInterpolant& interpolant, const frames::ForcingClock& clock) {
  const std::size_t n_samples = record.energy.size();
  VecX t(n_samples), tf(n_samples), kt(n_samples), kr(n_samples), vmax(n_samples), dist(n_samples), bal(n_samples),
      slope(n_samples);
  for (std::size_t k = 0; k < n_samples; ++k) {
    const auto& e = record.energy[k];
    const auto i = static_cast<Eigen::Index>(k);
    t(i) = e.time_s, tf(i) = e.forcing_time_s, kt(i) = e.kinetic_translational_J, kr(i) = e.kinetic_rotational_J;
    vmax(i) = e.max_speed_m_s, dist(i) = e.planet_distance_m, bal(i) = e.energy_balance_J;
    // the F_E that drives the pile (held at the start value in a reference run)
    slope(i) = frames::slope_angles(interpolant.at(clock.forcing_time(e.time_s)).effective).slope_rad;
  }
  artifact::Writer w(ctx.output, local::local_layout());
  if (record.quiet_state) local::write_quiet_start(w, record.quiet, *record.quiet_state);
  w.write("/series/time", t);
  w.write("/series/forcing_time", tf);
  w.write("/series/kinetic_translational", kt);
  w.write("/series/kinetic_rotational", kr);
  w.write("/series/max_speed", vmax);
  w.write("/series/planet_distance", dist);
  w.write("/series/energy_balance", bal);
  w.write("/series/slope_angle", slope);
  Eigen::MatrixXd times(static_cast<Eigen::Index>(record.snapshots.size()), 2);
  std::vector<artifact::XdmfFrame> frames_xdmf;
  for (std::size_t k = 0; k < record.snapshots.size(); ++k) {
    const auto& s = record.snapshots[k];
    const std::string g = fmt::format("/snapshots/{:06d}/", k);
    w.write(g + "position", s.position_m);
    w.write(g + "velocity", s.velocity_m_s);
    times.row(static_cast<Eigen::Index>(k)) << s.time_s, s.forcing_time_s;
    frames_xdmf.push_back({s.forcing_time_s,
                           g + "position",
                           {{"velocity", g + "velocity", 3, artifact::DType::f64},
                            {"radius", "/grains/radius", 1, artifact::DType::f64},
                            {"fixed", "/grains/fixed", 1, artifact::DType::u8}}});
  }
  w.write("/snapshot_times", times);
  const auto& p = sim.particles();
  const Eigen::Index n = static_cast<Eigen::Index>(p.size());
  VecX radius(n), mass(n);
  Eigen::Matrix<std::uint8_t, -1, 1> fixed(n);
  Eigen::Matrix<std::int64_t, -1, 1> id(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    radius(i) = p.radius_m[k], mass(i) = p.mass_kg[k], fixed(i) = p.fixed[k], id(i) = p.id[k];
  }
  const MatN3 pos = to_rows(p.position_m);
  w.write("/grains/radius", radius);
  w.write("/grains/mass", mass);
  w.write("/grains/fixed", fixed);
  w.write("/grains/id", id);
  w.write("/final/position", pos);
  w.write("/final/velocity", to_rows(p.velocity_m_s));
  w.write("/final/spin", to_rows(p.spin_rad_s));
  w.write_scalar("/window/start_time", window.start_s);
  w.write_scalar("/window/end_time", window.end_s);
  w.write_scalar("/window/hold", hold_s);
  w.write_scalar("/window/quiet_start_time", record.quiet.time_s);
  w.write_scalar("/window/quiet_start_kinetic_energy", record.quiet.kinetic_energy_J);
  w.write_scalar("/window/quiet_start_integrated_grain_fraction", quiet_grain_fraction(record.quiet, sim.particles()));
  w.write_scalar("/window/dt", sim.config().dt_s);
  w.write_string("/window/mode", no_flyby ? "no_flyby" : "flyby");
  w.write_string("/terms", terms.describe());
  // Summary over the window (after the hold): the start snapshot is the one at the hold's end.
  // the hold ends at the step nearest hold_s, up to half a step early
  const auto in_window = [&](double time) { return time >= hold_s - 0.5 * sim.config().dt_s; };
  Eigen::Index peak = -1;
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(n_samples); ++i)
    if (in_window(t(i)) && (peak < 0 || kt(i) + kr(i) > kt(peak) + kr(peak))) peak = i;
  const auto first = std::find_if(record.snapshots.begin(), record.snapshots.end(),
                                  [&](const local::Snapshot& s) { return in_window(s.time_s); });
  const local::Displacement moved = local::displacement(first->position_m, pos, p);
  double hold_max_J = 0;
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(n_samples) && !in_window(t(i)); ++i)
    hold_max_J = std::max(hold_max_J, kt(i) + kr(i));
  w.write_scalar("/summary/hold_max_kinetic_energy", hold_max_J);
  w.write_scalar("/summary/max_kinetic_energy", kt(peak) + kr(peak));
  const double all_steps = static_cast<double>(std::max<std::int64_t>(sim.step_count(), 1));
  w.write_scalar("/summary/integrated_fraction", 1.0 - static_cast<double>(record.sleep.slept_steps) / all_steps);
  w.write_scalar("/summary/naps", static_cast<double>(record.sleep.naps));
  w.write_scalar(
      "/summary/integrated_grain_fraction",
      record.sleep.moving_grain_steps / (all_steps * static_cast<double>(dem::free_grain_count(sim.particles()))));
  w.write_scalar("/summary/forcing_time_of_max_kinetic_energy", tf(peak));
  w.write_scalar("/summary/final_kinetic_energy", kt(n_samples - 1) + kr(n_samples - 1));
  w.write_scalar("/summary/max_speed", vmax.tail(static_cast<Eigen::Index>(n_samples) - peak).maxCoeff());
  w.write_scalar("/summary/max_displacement", moved.max_m);
  w.write_scalar("/summary/max_displacement_over_radius", moved.max_over_radius);
  w.write_scalar("/summary/displaced_grains", static_cast<double>(moved.grains_beyond_tenth_radius));
  const double drift = (bal.array() - bal(0)).abs().maxCoeff();
  const double scale = std::max((kt + kr).maxCoeff(), 1e-300);
  w.commit(
      ctx.provenance({{"energy_balance_drift", drift, "J", "max |balance(t) - balance(0)| (docs/physics.md)"},
                      {"energy_balance_drift_relative", drift / scale, "1", "the same / the largest kinetic energy"}}));
  artifact::write_xdmf(fs::path(ctx.output).replace_extension(".xdmf"), ctx.output, n, frames_xdmf);
  spdlog::info(
      "peak kinetic energy {:.3e} J at {:.1f} min from perigee; largest displacement {:.3f} radii ({} grains "
      "beyond 0.1 radius)",
      kt(peak) + kr(peak), tf(peak) / 60.0, moved.max_over_radius, moved.grains_beyond_tenth_radius);
}

/// The local scene: `grains` (the pile's, or grain quiescence's part of them) on the floor plane, in
/// the pile's materials, driven by the forcing of `site` on `clock`.
std::unique_ptr<dem::Simulation> make_scene(dem::Particles grains, const Pile& pile,
                                            const dem::SimulationConfig& config, const frames::SiteRecord& site,
                                            const frames::LocalTerms& terms, const frames::ForcingClock& clock) {
  auto sim = std::make_unique<dem::Simulation>(
      std::move(grains), std::vector<dem::Material>{pile.material, pile.ground}, config);  // pile, ground indices
  sim->add_wall(dem::PlaneWall{Vec3::Zero(), Vec3::UnitZ(), granular::ground_material_index});
  sim->add_force_term(frames::make_local_frame_force(site, terms, clock));
  return sim;
}

/// The parameters that act only from step 0 on (the window's end, the hold, the recording,
/// quiescence): runs that differ in nothing else start from the same quiet start.
bool acts_after_the_quiet_start(const std::string& key) {
  static const std::set<std::string> keys = {"end_distance",
                                             "hold",
                                             "no_flyby",
                                             "energy_interval",
                                             "snapshot_interval",
                                             "dense_snapshot_interval",
                                             "dense_window",
                                             "checkpoint_interval",
                                             "quiescence_kinetic_energy",
                                             "wake_change",
                                             "nap_wake_change",
                                             "sleep_after",
                                             "grain_kinetic_energy",
                                             "wake_damping",
                                             "grain_quiescence",
                                             "grain_quiescence_fraction",
                                             "keep_free_spins"};
  return keys.contains(key);
}

/// What a quiet start depends on, one "key: value" line each: the code (its identity, as cache keys
/// hold it: a rebuild at another commit of the same code takes the quiet start over), the pile and
/// forcing records (content hashes) and every parameter but those.
std::string quiet_start_fingerprint(const cli::StageContext& ctx) {
  static const std::string code = code_identity();
  std::string text = fmt::format("code: {}\n", code);
  const auto hashes = ctx.provenance({}).input_hashes;
  for (const char* input : {"sandpile", "forcing"}) text += fmt::format("{}: {}\n", input, hashes.at(input));
  for (const auto& spec : ctx.params.table().specs())
    if (!acts_after_the_quiet_start(spec.key))
      text += fmt::format("{}: {}\n", spec.key, ctx.params.value_text(spec.key));
  return text;
}

/// The lines of `theirs` that `ours` lacks and the other way round, for the refusal.
std::string fingerprint_difference(const std::string& theirs, const std::string& ours) {
  const auto lines = [](const std::string& text) {
    std::set<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.insert(line);
    return out;
  };
  const std::set<std::string> a = lines(theirs), b = lines(ours);
  std::string found, wanted;
  for (const auto& line : a) found += b.contains(line) ? "" : (found.empty() ? "" : "; ") + line;
  for (const auto& line : b) wanted += a.contains(line) ? "" : (wanted.empty() ? "" : "; ") + line;
  return found + " (this run: " + wanted + ")";
}

/// Takes over the quiet start of the run at `from`: `scene` starts from the state it left.
local::QuietStartOutcome take_quiet_start(const cli::StageContext& ctx, const fs::path& from, dem::Simulation& scene,
                                          local::Record& record) {
  auto [outcome, kept] = local::read_quiet_start(artifact::Reader(from, local::local_layout()));
  const std::string ours = quiet_start_fingerprint(ctx);
  if (kept.fingerprint != ours)
    throw InputError(InputProblem{from.string(), "/quiet_start/fingerprint",
                                  fingerprint_difference(kept.fingerprint, ours),
                                  "the quiet start of this run's pile, forcing, code and parameters before step 0"});
  scene.import_state(kept.state);
  spdlog::info("quiet start taken over from {}: {:.3g} J after {:.0f} s damped", from.string(),
               outcome.kinetic_energy_J, outcome.time_s);
  record.quiet_state = std::move(kept);
  return outcome;
}

/// The quiet start (local/quiet_start.hpp) in a scene of its own whose forcing stands at the window
/// start; `scene` then starts at step 0 from the state it reached, springs and forces included.
local::QuietStartOutcome start_quietly(const cli::StageContext& ctx, const Pile& pile,
                                       const dem::SimulationConfig& config, const frames::SiteRecord& site,
                                       const frames::LocalTerms& terms, double window_start_s, dem::Simulation& scene,
                                       local::Record& record) {
  const cli::Params& p = ctx.params;
  const auto quiet =
      make_scene(pile.grains, pile, config, site, terms, frames::ForcingClock{window_start_s, 0.0, true});
  if (p.flag("loaded_contacts") && !pile.contacts.pair_id_p.empty()) quiet->seed_pair_history(pile.contacts);
  local::QuietStart q;
  q.damping_rate_1_s = p.real("quiet_damping");
  q.kinetic_energy_J = p.real("quiet_kinetic_energy");
  q.max_time_s = p.real("quiet_max_time");
  q.grains.grain_kinetic_energy_J = p.real("quiet_grain_kinetic_energy");
  q.grains.make_scene = [&pile, config, &site, terms, window_start_s](dem::Particles part) {
    return make_scene(std::move(part), pile, config, site, terms, frames::ForcingClock{window_start_s, 0.0, true});
  };
  const local::QuietStartOutcome outcome = local::settle_quietly(*quiet, q);
  dem::RestartState state = quiet->export_state();
  state.step = 0;
  scene.import_state(state);
  record.quiet_state = local::QuietStartState{std::move(state), quiet_start_fingerprint(ctx)};
  spdlog::info("quiet start: {:.3g} J after {:.0f} s damped at {:.3g}/s{}", outcome.kinetic_energy_J, outcome.time_s,
               p.real("quiet_damping"),
               q.grains.grain_kinetic_energy_J > 0
                   ? fmt::format(", {:.3f} of its grain-steps integrated", quiet_grain_fraction(outcome, pile.grains))
                   : "");
  return outcome;
}

/// The scene's state at step 0: the build's, with its springs, or the quiet start's (its own, or
/// the one another run left).
local::QuietStartOutcome start_from_build(const cli::StageContext& ctx, const Pile& pile,
                                          const dem::SimulationConfig& config, const frames::SiteRecord& site,
                                          const frames::LocalTerms& terms, double window_start_s,
                                          dem::Simulation& scene, local::Record& record) {
  const cli::Params& p = ctx.params;
  if (const auto from = ctx.inputs.find("quiet_start"); from != ctx.inputs.end())
    return take_quiet_start(ctx, from->second, scene, record);
  if (p.real("quiet_damping") > 0) return start_quietly(ctx, pile, config, site, terms, window_start_s, scene, record);
  if (p.flag("loaded_contacts") && !pile.contacts.pair_id_p.empty()) {
    scene.seed_pair_history(pile.contacts);
    spdlog::info("{} contacts start with the build's springs", pile.contacts.pair_id_p.size());
  }
  return {};
}

/// Restores the scene and the record of a checkpoint of this run; returns the wall time already spent.
double resume_from(cli::StageContext& ctx, const fs::path& checkpoint_file, const local::Schedule& schedule,
                   dem::Simulation& scene, local::Record& record) {
  local::Checkpoint c = local::read_checkpoint(checkpoint_file);
  const double earlier_wall_s = ctx.resume(c.stamp, checkpoint_file);
  // The stamp proves the parameters and inputs; the step must also lie within this run.
  if (c.state.step < 0 || c.state.step > schedule.total_steps)
    throw InputError(InputProblem{checkpoint_file.string(), "/state/step", std::to_string(c.state.step),
                                  fmt::format("a step of this run, 0 to {}", schedule.total_steps)});
  scene.import_state(c.state);
  record = std::move(c.record);
  spdlog::info("resuming at step {} of {}", c.state.step, schedule.total_steps);
  return earlier_wall_s;
}

local::Quiescence quiescence_from(const cli::Params& p, const Pile& pile, const dem::SimulationConfig& config,
                                  const frames::SiteRecord& site, const frames::LocalTerms& terms,
                                  const frames::ForcingClock& clock) {
  local::Quiescence q;
  q.kinetic_energy_J = p.real("quiescence_kinetic_energy");
  q.wake_change = p.real("wake_change");
  q.nap_wake_change = p.real("nap_wake_change");
  const double look_s = static_cast<double>(q.sample_every_steps) * config.dt_s;
  q.quiet_looks = std::max(1, static_cast<int>(std::ceil(p.real("sleep_after") / look_s - 1e-9)));
  q.wake_damping_1_s = p.real("wake_damping");
  q.grain_kinetic_energy_J = p.real("grain_kinetic_energy");
  // settings that only a pile that can sleep uses are refused without quiescence, not ignored
  for (const auto& [key, value] :
       {std::pair{"wake_damping", q.wake_damping_1_s}, std::pair{"grain_kinetic_energy", q.grain_kinetic_energy_J},
        std::pair{"nap_wake_change", q.nap_wake_change}})
    if (value > 0 && q.kinetic_energy_J <= 0)
      throw InputError(InputProblem{"parameters", key, fmt::format("{}", value),
                                    "0, or quiescence_kinetic_energy > 0 (a pile that never sleeps never uses it)"});
  q.keep_free_spins = p.flag("keep_free_spins");
  for (const char* key : {"grain_quiescence", "keep_free_spins"})
    if (p.flag(key) && q.kinetic_energy_J <= 0)
      throw InputError(InputProblem{"parameters", key, "true", "quiescence_kinetic_energy > 0"});
  if (p.flag("grain_quiescence")) {
    q.max_moving_fraction = p.real("grain_quiescence_fraction");
    q.make_scene = [&pile, config, &site, terms, clock](dem::Particles part) {
      return make_scene(std::move(part), pile, config, site, terms, clock);
    };
  }
  return q;
}

void run(cli::StageContext& ctx) {
  const auto& p = ctx.params;
  Pile pile = read_pile(ctx.input("sandpile"), p.flag("start_at_rest"));
  const frames::SiteRecord site = frames::read_site_record(ctx.input("forcing"), p.text("site"));
  const artifact::Reader forcing(ctx.input("forcing"), frames::forcing_layout());
  const local::Window window = local::window_from_distances(forcing.vector("/time"), forcing.vector("/planet_distance"),
                                                            p.real("start_distance") * p.real("planet_radius"),
                                                            p.real("end_distance") * p.real("planet_radius"));
  const frames::ForcingClock clock{window.start_s, p.real("hold"), p.flag("no_flyby")};
  const frames::SiteInterpolant interpolant(site);
  const double dt = time_step(p, pile, interpolant.at(window.start_s).effective.norm());
  dem::SimulationConfig config;
  config.dt_s = dt;
  config.skin_m = p.real("skin");
  config.overlap_limit_fraction = p.real("overlap_limit");
  if (p.real("critical_speed") > 0) config.critical_speed_m_s = p.real("critical_speed");
  config.rolling_model = dem::rolling_model_from_name(p.text("rolling_model"));
  const double duration = p.real("hold") + (window.end_s - window.start_s);
  const local::Schedule schedule = local::make_schedule(dt, duration, p.real("energy_interval"),
                                                        p.real("snapshot_interval"), p.real("dense_snapshot_interval"),
                                                        forcing.scalar("/perigee_time"), p.real("dense_window"), clock);
  const frames::LocalTerms terms = terms_from(p);
  const std::unique_ptr<dem::Simulation> sim = make_scene(pile.grains, pile, config, site, terms, clock);
  dem::Simulation& scene = *sim;
  const fs::path checkpoint_file = restart::checkpoint_path(ctx.output);
  local::Record record;
  double earlier_wall_s = 0;
  if (ctx.extra.count("--resume") && fs::exists(checkpoint_file))
    earlier_wall_s = resume_from(ctx, checkpoint_file, schedule, scene, record);
  else
    record.quiet = start_from_build(ctx, pile, config, site, terms, window.start_s, scene, record);
  spdlog::info("{} grains, {}, dt {:.4g} s, {} steps ({:.2f} h simulated, window {:.2f} h)", scene.particles().size(),
               terms.describe(), dt, schedule.total_steps, duration / 3600, (window.end_s - window.start_s) / 3600);
  local::run(
      scene, schedule, clock, interpolant, record, p.real("checkpoint_interval"),
      [&](const local::Record& r) {
        local::write_checkpoint(checkpoint_file, {scene.export_state(), r, ctx.checkpoint_stamp()});
      },
      earlier_wall_s, quiescence_from(p, pile, config, site, terms, clock));
  write_output(ctx, scene, record, window, p.real("hold"), terms, p.flag("no_flyby"), interpolant, clock);
  fs::remove(checkpoint_file);
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
