// The local simulation (issue 7): window, schedule, a pile under a steady and a tilted field,
// and an exact resume after a kill.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/granular/layout.hpp"
#include "tidepile/local/checkpoint.hpp"
#include "tidepile/local/local_artifact.hpp"
#include "tidepile/local/local_run.hpp"
#include "tidepile/local/quiet_start.hpp"

namespace fs = std::filesystem;
using namespace tidepile;
using tidepile::testing::bin;
using tidepile::testing::run_process;

namespace {

constexpr double pile_gravity_m_s2 = 1e-3;

local::Quiescence quiescence(double kinetic_energy_J, double wake_change) {
  local::Quiescence q;
  q.kinetic_energy_J = kinetic_energy_J;
  q.wake_change = wake_change;
  return q;
}

class LocalStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tidepile-local-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    // A 40-grain gravel pile (about a second to build) and a real forcing at p_y.
    ASSERT_EQ(
        sh(bin("tidepile-sandpile") +
           " --quiet --set free_grains=40 --set floor_radius=0.25 --set outlet_radius=0.08 --set top_radius=0.12"
           " --set gravity=1e-3 --set outlet_height=0.1 --set cone_height=0.1 --set material=gravel --out pile.h5")
            .exit_code,
        0);
    // The same with the frictionless material; its floor spheres are of the ground material (gravel).
    ASSERT_EQ(
        sh(bin("tidepile-sandpile") +
           " --quiet --set free_grains=40 --set floor_radius=0.25 --set outlet_radius=0.08 --set top_radius=0.12"
           " --set gravity=1e-3 --set outlet_height=0.1 --set cone_height=0.1 --set material=smooth --out smooth.h5")
            .exit_code,
        0);
    ASSERT_EQ(sh(bin("tidepile-rubblepile") + " --quiet --out body.h5 && " + bin("tidepile-flyby") +
                 " --quiet --set trajectory=2 --in body=body.h5 --out flyby.h5 && " + bin("tidepile-forcing") +
                 " --quiet --set sites=p_y --set map_longitudes=4 --set map_latitudes=2 --in body=body.h5"
                 " --in flyby=flyby.h5 --out forcing.h5")
                  .exit_code,
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static tidepile::testing::ProcessResult sh(const std::string& command) {
    return run_process("cd " + dir_.string() + " && " + command);
  }
  /// Runs `command --out out` and kills it (SIGKILL) as soon as its first checkpoint is on disk
  /// (or after 10 s): mid-run however fast the machine.
  static void kill_at_first_checkpoint(const std::string& command, const std::string& out) {
    sh("{ " + command + " --out " + out + " & pid=$!; i=0; while [ ! -f " + out +
       ".checkpoint.h5 ] && [ $i -lt 400 ]; do sleep 0.025; i=$((i+1)); done; kill -KILL $pid; wait $pid; }");
  }

  /// A field g (m/s²) along −z that tilts toward +x by `tilt_rad` from forcing time `switch_s` on
  /// (the tidal term's −d²R_C/dt² carries the tilt; the planet's own pull is nil, GM = 0).
  static frames::SiteRecord tilting_field(double g, double tilt_rad, double switch_s) {
    // Samples either side of the switch so that the interpolant's three-point slopes keep the ramp
    // within [switch − 0.5 s, switch + 1 s].
    const VecX offsets = (VecX(9) << -switch_s, -switch_s / 2, -1.0, -0.5, 0.0, 0.5, 1.0, 50.0, 1e4).finished();
    frames::SiteRecord rec;
    rec.time_s = offsets.array() + switch_s;
    const Eigen::Index n = rec.time_s.size();
    rec.omega = rec.omega_dot = rec.com_acceleration = MatN3::Zero(n, 3);
    rec.planet_position = MatN3::Constant(n, 3, 1e12);
    rec.self_gravity = Vec3(0, 0, -g);
    rec.self_gravity_gradient = Mat3::Zero();
    rec.site_position = Vec3::Zero();
    rec.effective_gravity = MatN3::Zero(n, 3);
    for (Eigen::Index k = 0; k < n; ++k) {
      const double on = offsets(k) < 0 ? 0.0 : offsets(k) == 0 ? 0.5 : 1.0;
      rec.com_acceleration(k, 0) = -on * g * std::tan(tilt_rad);
      rec.effective_gravity.row(k) = rec.self_gravity - rec.com_acceleration.row(k).transpose();
    }
    return rec;
  }

  /// A field g (m/s²) that tilts from −z towards +x at a steady rate, to `tilt_rad` at `ramp_s`, then
  /// stays (the slow turn of a flyby's forcing, far from perigee).
  static frames::SiteRecord ramping_field(double g, double tilt_rad, double ramp_s) {
    constexpr Eigen::Index samples = 41;
    frames::SiteRecord rec;
    rec.time_s = VecX::LinSpaced(samples, 0.0, ramp_s);
    rec.time_s(samples - 1) = 1e4;  // past the ramp: constant
    rec.omega = rec.omega_dot = rec.com_acceleration = MatN3::Zero(samples, 3);
    rec.planet_position = MatN3::Constant(samples, 3, 1e12);
    rec.self_gravity = Vec3(0, 0, -g);
    rec.self_gravity_gradient = Mat3::Zero();
    rec.site_position = Vec3::Zero();
    rec.effective_gravity = MatN3::Zero(samples, 3);
    for (Eigen::Index k = 0; k < samples; ++k) {
      const double tilt = tilt_rad * std::min(1.0, rec.time_s(k) / ramp_s);
      rec.com_acceleration(k, 0) = -g * std::tan(tilt);
      rec.effective_gravity.row(k) = rec.self_gravity - rec.com_acceleration.row(k).transpose();
    }
    return rec;
  }

  /// The quiescence tests' run: the pile brought to rest by a quiet start under `field` at t = 0 (a
  /// frozen clock, as the stage's), then run for `duration_s` under `field` with `q`; its final
  /// positions.
  static MatN3 run_after_a_quiet_start(const frames::SiteRecord& field, double duration_s, const local::Quiescence& q,
                                       local::Record& record) {
    const frames::SiteInterpolant forcing(field);
    const frames::ForcingClock clock{};
    auto sim = pile_in_field(field, dem::RollingModel::constant_torque_held, 0.0, true, "pile.h5", {0.0, 0.0, true});
    (void)local::settle_quietly(*sim, {0.3, 1e-14, 600.0, 1.0, {}});
    dem::RestartState state = sim->export_state();
    state.step = 0;
    auto scene = pile_in_field(field, dem::RollingModel::constant_torque_held, 0.0, false, "pile.h5");
    scene->import_state(state);
    const local::Schedule schedule = local::make_schedule(1e-3, duration_s, 5.0, 10.0, 10.0, 0.0, 0.0, clock);
    local::run(
        *scene, schedule, clock, forcing, record, 1e9, [](const local::Record&) {}, 0, q);
    return to_rows(scene->particles().position_m);
  }

  /// A simulation of the pile under a uniform field g (m/s²) tilted by `tilt_rad` from −z.
  static std::unique_ptr<dem::Simulation> pile_under_field(
      double g, double tilt_rad, dem::RollingModel rolling = dem::RollingModel::constant_torque, double mu_t = 0.0,
      bool loaded = false, const std::string& pile = "pile.h5") {
    frames::SiteRecord rec;
    rec.time_s = VecX::LinSpaced(3, 0.0, 1e4);
    rec.effective_gravity = MatN3::Zero(3, 3);
    rec.omega = rec.omega_dot = rec.com_acceleration = MatN3::Zero(3, 3);
    rec.planet_position = MatN3::Constant(3, 3, 1e12);
    rec.self_gravity = g * Vec3(std::sin(tilt_rad), 0.0, -std::cos(tilt_rad));
    rec.self_gravity_gradient = Mat3::Zero();
    rec.site_position = Vec3::Zero();
    return pile_in_field(rec, rolling, mu_t, loaded, pile);
  }

  static std::unique_ptr<dem::Simulation> pile_in_field(const frames::SiteRecord& rec, dem::RollingModel rolling,
                                                        double mu_t, bool loaded, const std::string& pile,
                                                        const frames::ForcingClock& clock = {}) {
    const artifact::Reader r(dir_ / pile, granular::sandpile_layout());
    dem::Particles grains;
    const auto x = r.matrix("/grains/position");
    const auto radius = r.vector("/grains/radius");
    const auto mass = r.vector("/grains/mass");
    const auto fixed = r.vector<std::uint8_t>("/grains/fixed");
    const auto id = r.vector<std::int64_t>("/grains/id");
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      grains.add(id(i), x.row(i).transpose(), radius(i), mass(i), 0, fixed(i) != 0);
    auto sim = scene_over(std::move(grains), rec, rolling, mu_t, r.vector("/floor/plane_point").z(), clock);
    if (loaded) sim->seed_pair_history(granular::pile_contacts(r));  // as the stage does (loaded_contacts)
    return sim;
  }

  /// The scene of pile_in_field over any particles: what grain quiescence makes its sub-scenes with.
  static std::unique_ptr<dem::Simulation> scene_over(dem::Particles grains, const frames::SiteRecord& rec,
                                                     dem::RollingModel rolling, double mu_t, double floor_z_m,
                                                     const frames::ForcingClock& clock) {
    dem::SimulationConfig config;
    config.dt_s = 1e-3;
    config.skin_m = 0.003;
    config.critical_speed_m_s = 1e-10;
    config.rolling_model = rolling;
    dem::Material gravel = dem::material_by_name("gravel");
    gravel.mu_t = mu_t;
    auto sim = std::make_unique<dem::Simulation>(std::move(grains), std::vector<dem::Material>{gravel}, config);
    sim->add_wall(dem::PlaneWall{Vec3(0, 0, floor_z_m), Vec3::UnitZ(), 0});
    sim->add_force_term(frames::make_local_frame_force(rec, frames::LocalTerms{}, clock));
    return sim;
  }

  /// The grain-quiescence tests' scene: the 40-grain pile settled quietly under a constant field
  /// tilted 5°, its outermost grain then pushed outward at 1 cm/s, run for 60 s.
  struct Twist {
    frames::SiteRecord field;
    double floor_z_m = 0;
    dem::Particles pile;
    dem::RestartState start;
    local::Quiescence grains;  ///< grain quiescence over the scene of scene_over
    [[nodiscard]] double free_grains() const {
      return static_cast<double>(std::count(pile.fixed.begin(), pile.fixed.end(), 0));
    }
    /// 60 s at the 1 ms step of scene_over
    [[nodiscard]] static local::Schedule schedule() {
      return local::make_schedule(1e-3, 60.0, 5.0, 10.0, 10.0, 0.0, 0.0, {});
    }
    [[nodiscard]] static double steps() { return static_cast<double>(schedule().total_steps); }
  };
  static Twist twist_after_a_push() {
    Twist t;
    t.field = tilting_field(pile_gravity_m_s2, 5.0 * rad_per_deg, 1e3);  // constant over the run
    t.floor_z_m = artifact::Reader(dir_ / "pile.h5", granular::sandpile_layout()).vector("/floor/plane_point").z();
    auto settled = pile_in_field(t.field, dem::RollingModel::constant_torque_held, 0.0, true, "pile.h5");
    (void)local::settle_quietly(*settled, {0.3, 1e-14, 600.0, 1.0, {}});
    t.start = settled->export_state();
    t.start.step = 0;
    t.pile = settled->particles();
    const dem::Particles& p = t.pile;
    std::size_t pushed = 0;
    const auto off_axis = [&](std::size_t i) { return p.position_m[i].head<2>().norm(); };
    for (std::size_t i = 0; i < p.size(); ++i)
      if (!p.fixed[i] && (p.fixed[pushed] || off_axis(i) > off_axis(pushed))) pushed = i;
    const Vec3 outward(p.position_m[pushed].x(), p.position_m[pushed].y(), 0.0);
    t.start.velocity_m_s.row(static_cast<Eigen::Index>(pushed)) = 1e-2 * outward.normalized().transpose();
    t.grains = quiescence(1e-14, 1e-4);
    const frames::SiteRecord field = t.field;
    const double floor_z = t.floor_z_m;
    t.grains.make_scene = [field, floor_z](dem::Particles part) {
      return scene_over(std::move(part), field, dem::RollingModel::constant_torque_held, 0.0, floor_z, {});
    };
    t.grains.max_moving_fraction = 0.6;  // a 40-grain pile: a grain's two rings are a third of it
    return t;
  }
  /// Runs the twist from its start (or from `from`) to the end; `checkpoint` sees the scene and the
  /// record at every recording point. Returns the final positions.
  static MatN3 run_twist(const Twist& t, const local::Quiescence& q, local::Record& record,
                         const std::function<void(dem::Simulation&, const local::Record&)>& checkpoint = {},
                         const dem::RestartState* from = nullptr) {
    auto scene = pile_in_field(t.field, dem::RollingModel::constant_torque_held, 0.0, false, "pile.h5");
    scene->import_state(from ? *from : t.start);
    const frames::SiteInterpolant forcing(t.field);
    local::run(
        *scene, Twist::schedule(), {}, forcing, record, 0.0,
        [&](const local::Record& r) {
          if (checkpoint) checkpoint(*scene, r);
        },
        0, q);
    return to_rows(scene->particles().position_m);
  }

  static double final_kinetic_J(const local::Record& r) {
    return r.energy.back().kinetic_translational_J + r.energy.back().kinetic_rotational_J;
  }
  /// A quiescent twist agrees with the exact one: its kinetic energy at the end within 1 %, every
  /// grain within the 0.05 radius.
  static void expect_twist_agrees(const Twist& twist, const MatN3& held, const local::Record& held_record,
                                  const MatN3& exact, const local::Record& exact_record) {
    EXPECT_NEAR(final_kinetic_J(held_record), final_kinetic_J(exact_record), 0.01 * final_kinetic_J(exact_record));
    const std::vector<double>& radius = twist.pile.radius_m;
    for (std::size_t i = 0; i < radius.size(); ++i)
      EXPECT_LT((held.row(static_cast<Eigen::Index>(i)) - exact.row(static_cast<Eigen::Index>(i))).norm() / radius[i],
                0.05)
          << "grain " << i;
  }

  static local::Displacement moved_after(dem::Simulation& sim, double seconds) {
    MatN3 before(sim.particles().size(), 3), after(sim.particles().size(), 3);
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      before.row(static_cast<Eigen::Index>(i)) = sim.particles().position_m[i];
    sim.step(std::llround(seconds / sim.config().dt_s));
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      after.row(static_cast<Eigen::Index>(i)) = sim.particles().position_m[i];
    return local::displacement(before, after, sim.particles());
  }
  static inline fs::path dir_;
};

}  // namespace

TEST(LocalWindow, CrossingsOfTheRequestedDistances) {
  const VecX t = VecX::LinSpaced(201, -1000.0, 1000.0);
  const VecX d = (1e7 + 10.0 * t.array().abs()).matrix();  // V-shaped pass, perigee at t = 0
  const local::Window w = local::window_from_distances(t, d, 1e7 + 5000.0, 1e7 + 2500.0);
  EXPECT_NEAR(w.start_s, -500.0, 1e-9);
  EXPECT_NEAR(w.end_s, 250.0, 1e-9);
  EXPECT_THROW(local::window_from_distances(t, d, 1e7 + 20000.0, 1e7), InputError);
  // closer than the perigee: never reached, no window (it used to run backwards, then crash)
  EXPECT_THROW(local::window_from_distances(t, d, 1e7 + 5000.0, 1e7 - 10.0), InputError);
  EXPECT_THROW(local::window_from_distances(t, d, 1e7 - 10.0, 1e7 + 2500.0), InputError);
  EXPECT_NO_THROW(local::window_from_distances(t, d, 1e7, 1e7));
}

TEST(LocalWindow, ScheduleHasStartHoldDenseAndEndSnapshots) {
  const frames::ForcingClock clock{-3600.0, 100.0, false};
  const local::Schedule s = local::make_schedule(0.5, 100.0 + 7200.0, 10.0, 3600.0, 60.0, 0.0, 300.0, clock);
  EXPECT_EQ(s.total_steps, 14600);
  EXPECT_EQ(s.energy_every_steps, 20);
  const auto has = [&](std::int64_t step) {
    return std::find(s.snapshot_steps.begin(), s.snapshot_steps.end(), step) != s.snapshot_steps.end();
  };
  EXPECT_TRUE(has(0));
  EXPECT_TRUE(has(200));                     // end of the hold
  EXPECT_TRUE(has(2 * (100 + 3600 - 300)));  // first dense snapshot: forcing time −300 s
  EXPECT_TRUE(has(2 * (100 + 3600 + 300)));  // last dense one
  EXPECT_TRUE(has(14600));
  EXPECT_EQ(s.snapshot_steps.size(), 3u + 2u + 11u);  // 0, hold, end; 3600 and 7200 s; 11 dense
}

// The pile was settled under 1e-3 m/s² along −z: started from the build's contact springs (as the
// stage does, loaded_contacts) the same field keeps it in place, with the rolling friction held at
// rest (srm12-held) and a twisting friction. (A cold start, unloaded springs, slumps: in the rising-
// funnel 40-grain pile one top grain then rolls 1.9 radii after the first 50 s.) Neither is optional here:
// the paper's constant torque (srm12) resists a slow roll only in proportion to its rate, so the
// pile creeps (it sinks ~0.03 mm per 40 s here, 4.5x less at 4x smaller dt); and with the
// paper's μ_t = 0 the top grain, resting on a single grain that twists freely about its own lower
// contact, swings round like a pendulum (~30 s period, 0.4 radius) for ever.
TEST_F(LocalStage, SteadyFieldKeepsThePileStillWhenRollingAndTwistingHold) {
  auto sim = pile_under_field(pile_gravity_m_s2, 0.0, dem::RollingModel::constant_torque_held, 0.3, true);
  moved_after(*sim, 50.0);
  const local::Displacement d = moved_after(*sim, 100.0);
  EXPECT_EQ(d.grains_beyond_tenth_radius, 0) << d.max_over_radius;
}

// The same pile with the paper's materials and model does move: the two effects above.
TEST_F(LocalStage, SteadyFieldMovesThePileWithThePapersConstantTorqueAndNoTwistingFriction) {
  auto sim = pile_under_field(pile_gravity_m_s2, 0.0);
  moved_after(*sim, 50.0);
  EXPECT_GT(moved_after(*sim, 100.0).max_over_radius, 0.1);
}

// A grain of the gravel pile has several contacts at once, each with a capped constant-torque
// rolling friction: the caps share the grain's inertia (EngineState::kinematics), so their sum
// cannot overshoot and feed the period-2 mode. Energy conservation: the change of kinetic plus
// spring energy equals the external work minus the dissipated work (before the shares, the ledger
// booked ~2.5× the external work as dissipated).
TEST_F(LocalStage, GravelPileEnergyLedgerClosesWithManyContactsPerGrain) {
  auto sim = pile_under_field(pile_gravity_m_s2, 0.0);
  sim->step(50000);
  const auto stored = [](const dem::Energies& e) {
    return e.kinetic_translational_J + e.kinetic_rotational_J + e.spring_normal_J + e.spring_tangential_J;
  };
  const dem::Energies before = sim->energies();
  sim->step(40000);
  const dem::Energies after = sim->energies();
  const double external_J = after.external_work_J - before.external_work_J;
  const double dissipated_J = after.dissipated_J - before.dissipated_J;
  ASSERT_GT(external_J, 0);
  EXPECT_NEAR(stored(after) - stored(before), external_J - dissipated_J, 0.02 * external_J)
      << "external " << external_J << " J, dissipated " << dissipated_J << " J";
}

// Tilted beyond the critical slope of gravel (atan 1.31 = 52.6°, paper Eq. 8), the pile slides.
TEST_F(LocalStage, FieldTiltedBeyondTheCriticalSlopeAvalanches) {
  auto sim = pile_under_field(pile_gravity_m_s2, 70.0 * rad_per_deg);
  const local::Displacement d = moved_after(*sim, 60.0);
  EXPECT_GT(d.grains_beyond_tenth_radius, 10) << d.max_over_radius;
  EXPECT_GT(d.max_over_radius, 1.0);
}

// Issue 31, lever 1: the quiet start brings a 200-grain gravel pile, built under gravity along −z,
// to rest under a field tilted by 5°, with the stage's rolling model and the paper's μ_t = 0
// (free twists, which only the damping stops). Its kinetic energy stays at most the level for a
// whole check interval; the energy ledger books what the damping took, so the balance stays
// constant (within the 2 % of the ledger test above, of the energy dissipated); and left undamped
// afterwards the pile stays at rest (no grain moves by 0.01 radius in 60 s).
TEST_F(LocalStage, QuietStartBringsA200GrainPileToRestUnderATiltedField) {
  // built here, not in the fixture: each test runs in a process of its own, with its own fixture
  ASSERT_EQ(
      sh(bin("tidepile-sandpile") +
         " --quiet --set free_grains=200 --set floor_radius=0.35 --set outlet_radius=0.08 --set top_radius=0.12"
         " --set gravity=1e-3 --set outlet_height=0.1 --set cone_height=0.1 --set material=gravel --out pile200.h5")
          .exit_code,
      0);
  auto sim = pile_under_field(pile_gravity_m_s2, 5.0 * rad_per_deg, dem::RollingModel::constant_torque_held, 0.0, true,
                              "pile200.h5");
  sim->step(1);
  const dem::Energies before = sim->energies();
  const local::QuietStart level{0.3, 1e-14, 600.0, 1.0, {}};
  const local::QuietStartOutcome q = local::settle_quietly(*sim, level);
  const dem::Energies after = sim->energies();
  EXPECT_GT(q.time_s, level.check_interval_s);
  EXPECT_LE(q.kinetic_energy_J, level.kinetic_energy_J);
  EXPECT_EQ(q.steps, sim->step_count() - 1);
  const double dissipated_J = after.dissipated_J - before.dissipated_J;
  ASSERT_GT(dissipated_J, 0);
  EXPECT_NEAR(after.balance(), before.balance(), 0.02 * dissipated_J) << "dissipated " << dissipated_J << " J";
  const local::Displacement d = moved_after(*sim, 60.0);
  EXPECT_LT(d.max_over_radius, 0.01);
}

// The quiet start with grain quiescence (quiet_grain_kinetic_energy): a grain at most that loud
// for 3 s is held while the loud grains and their rings are damped. On the twist's pile (at rest,
// its outermost grain pushed at 1 cm/s) it ends at the level integrating at most half the grain-
// steps of the whole pile's quiet start, and the pile it leaves stands under its own forces:
// undamped, every grain free, no grain moves by 0.01 radius in 60 s (a grain held out of balance
// would start to move).
TEST_F(LocalStage, AQuietStartWithGrainQuiescenceHoldsQuietGrainsAndLeavesThePileAtRest) {
  const Twist t = twist_after_a_push();
  const frames::ForcingClock frozen_clock{0.0, 0.0, true};
  const auto pushed_pile = [&] {
    auto sim = pile_in_field(t.field, dem::RollingModel::constant_torque_held, 0.0, false, "pile.h5", frozen_clock);
    sim->import_state(t.start);
    return sim;
  };
  const local::QuietStart whole{0.3, 1e-14, 600.0, 1.0, {}};
  local::QuietStart held = whole;
  held.grains.grain_kinetic_energy_J = whole.kinetic_energy_J / t.free_grains();  // the level shared out
  held.grains.max_moving_fraction = t.grains.max_moving_fraction;
  held.grains.make_scene = t.grains.make_scene;
  auto exact = pushed_pile();
  const local::QuietStartOutcome e = local::settle_quietly(*exact, whole);
  auto sim = pushed_pile();
  const local::QuietStartOutcome q = local::settle_quietly(*sim, held);
  EXPECT_LE(q.kinetic_energy_J, whole.kinetic_energy_J);
  EXPECT_GT(q.moving_grain_steps, 0.0);
  EXPECT_LT(q.moving_grain_steps, 0.5 * static_cast<double>(e.steps) * t.free_grains())
      << "the whole pile's quiet start took " << e.steps << " steps";
  const local::Displacement d = moved_after(*sim, 60.0);
  EXPECT_LT(d.max_over_radius, 0.01);
}

// A pile that cannot settle (tilted beyond gravel's critical slope, it slides on) is stopped at
// quiet_max_time with the energy it reached, not run for ever.
TEST_F(LocalStage, APileThatCannotSettleIsStoppedWithTheEnergyItReached) {
  auto sim = pile_under_field(pile_gravity_m_s2, 70.0 * rad_per_deg, dem::RollingModel::constant_torque_held);
  try {
    (void)local::settle_quietly(*sim, {0.3, 1e-14, 20.0, 1.0, {}});
    ADD_FAILURE() << "a sliding pile was called quiet";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot settle"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("after a quiet start of 20 s"), std::string::npos) << e.what();
  }
  EXPECT_NEAR(sim->time_s(), 20.0, 1.0);
}

// Issue 31, lever 2: with quiescence, the quiet pile under a constant field sleeps (its steps are
// skipped), and the field tilted to 58° at t = 100 s, beyond gravel's critical slope (atan 1.31 =
// 52.6°, paper Eq. 8), wakes it within the wake probe (1 s) and it slides. Over the slide the same
// grains are displaced (> 0.1 radius) as in the run that integrates every step, up to 10 % of them,
// and its front runs as far downslope within 10 %. (Grain by grain the slide is chaotic: single
// paths differ by radii between the two runs, as they would from any change in the last bit.)
TEST_F(LocalStage, QuiescencePutsAQuietPileToSleepAndASlopeStepWakesIt) {
  const frames::SiteRecord field = tilting_field(pile_gravity_m_s2, 58.0 * rad_per_deg, 100.0);
  const auto run = [&](const local::Quiescence& q, local::Record& record) {
    return run_after_a_quiet_start(field, 130.0, q, record);
  };
  local::Record every_step, sleeping, settling;
  const MatN3 exact = run({}, every_step);
  const MatN3 slept = run(quiescence(1e-14, 1e-4), sleeping);
  local::Quiescence with_settle = quiescence(1e-14, 1e-4);
  with_settle.wake_damping_1_s = 20.0;  // the step's wake settles the pile for a look: the slide follows
  const MatN3 settled = run(with_settle, settling);
  EXPECT_EQ(every_step.sleep.slept_steps, 0);
  EXPECT_GT(sleeping.sleep.naps, 0);
  EXPECT_GT(sleeping.sleep.slept_steps, 90000) << "asleep for most of the 100 s before the step";
  const auto kinetic_at = [](const local::Record& r, double t) {
    for (const auto& e : r.energy)
      if (e.time_s >= t) return e.kinetic_translational_J + e.kinetic_rotational_J;
    return 0.0;
  };
  EXPECT_GT(kinetic_at(sleeping, 105.0), 1e3 * 1e-14) << "awake and sliding 5 s after the step";
  const MatN3& start = every_step.snapshots.front().position_m;
  const VecX radius = artifact::Reader(dir_ / "pile.h5", granular::sandpile_layout()).vector("/grains/radius");
  const auto displaced = [&](const MatN3& end) {
    std::vector<double> over_radius;
    for (Eigen::Index i = 0; i < end.rows(); ++i) over_radius.push_back((end.row(i) - start.row(i)).norm() / radius(i));
    return over_radius;
  };
  const std::vector<double> a = displaced(exact);
  const auto count = [](const std::vector<double>& d) {
    return std::count_if(d.begin(), d.end(), [](double x) { return x > 0.1; });
  };
  EXPECT_GT(count(a), 10);
  const auto front_m = [&](const MatN3& end) { return (end - start).col(0).maxCoeff(); };  // downslope: +x
  for (const MatN3* other : {&slept, &settled}) {
    const std::vector<double> b = displaced(*other);
    EXPECT_NEAR(static_cast<double>(count(b)), static_cast<double>(count(a)), 0.1 * static_cast<double>(count(a)));
    int differ = 0;  // grains displaced in one run and not in the other
    for (std::size_t i = 0; i < a.size(); ++i) differ += (a[i] > 0.1) != (b[i] > 0.1);
    EXPECT_LE(differ, 0.1 * static_cast<double>(count(a)));
    EXPECT_NEAR(front_m(*other), front_m(exact), 0.1 * front_m(exact));
  }
}

// Issue 31, the settle after a wake: under a field that tilts slowly (6° over 100 s, far below the
// critical slope), a quiet pile sleeps and is woken at every wake_change of the field. A wake steps
// the forcing the pile slept through, and the step sets it ringing; the run that damps the grains
// that slept for the look after each wake (wake_damping) falls asleep again sooner, so it skips
// more of the ramp, and it ends within the 0.05 radius of the run that integrates every step.
TEST_F(LocalStage, TheSettleAfterAWakeLetsThePileSleepSoonerAndEndsWhereTheExactRunDoes) {
  const frames::SiteRecord field = ramping_field(pile_gravity_m_s2, 6.0 * rad_per_deg, 100.0);
  const auto run = [&](const local::Quiescence& q, local::Record& record) {
    return run_after_a_quiet_start(field, 110.0, q, record);
  };
  local::Record exact_record, plain_record, settled_record;
  local::Quiescence settling = quiescence(1e-14, 1e-3);
  settling.wake_damping_1_s = 20.0;
  const MatN3 exact = run({}, exact_record), plain = run(quiescence(1e-14, 1e-3), plain_record),
              settled = run(settling, settled_record);
  ASSERT_GT(plain_record.sleep.naps, 5) << "woken again and again by the ramp";
  EXPECT_GT(static_cast<double>(settled_record.sleep.slept_steps),
            1.5 * static_cast<double>(plain_record.sleep.slept_steps))
      << "asleep again sooner after each wake: " << settled_record.sleep.slept_steps << " against "
      << plain_record.sleep.slept_steps << " steps skipped";
  const VecX radius = artifact::Reader(dir_ / "pile.h5", granular::sandpile_layout()).vector("/grains/radius");
  for (Eigen::Index i = 0; i < exact.rows(); ++i) {
    EXPECT_LT((settled.row(i) - exact.row(i)).norm() / radius(i), 0.05) << "grain " << i << ", settled";
    EXPECT_LT((plain.row(i) - exact.row(i)).norm() / radius(i), 0.05) << "grain " << i << ", without the settle";
  }
}

// Issue 31, the nap's own wake: under the same slowly tilting field, a nap of the whole pile that
// ends at ten times the wake_change (nap_wake_change) is longer: fewer naps, each skipping several
// times the steps of one that ends at wake_change (the pile's larger step up at each wake then
// rings longer, so the steps skipped in all need not grow: gravel's windows, docs/local.md), and
// the run still ends within the 0.05 radius of the run that integrates every step.
TEST_F(LocalStage, ANapThatEndsAtItsOwnLargerChangeIsLongerAndEndsWhereTheExactRunDoes) {
  const frames::SiteRecord field = ramping_field(pile_gravity_m_s2, 6.0 * rad_per_deg, 100.0);
  const auto run = [&](const local::Quiescence& q, local::Record& record) {
    return run_after_a_quiet_start(field, 110.0, q, record);
  };
  local::Quiescence short_naps = quiescence(1e-14, 1e-3);
  short_naps.wake_damping_1_s = 20.0;
  local::Quiescence long_naps = short_naps;
  long_naps.nap_wake_change = 1e-2;
  local::Record exact_record, short_record, long_record;
  const MatN3 exact = run({}, exact_record);
  (void)run(short_naps, short_record);
  const MatN3 longer = run(long_naps, long_record);
  ASSERT_GT(short_record.sleep.naps, 5) << "woken again and again by the ramp";
  EXPECT_LT(long_record.sleep.naps, short_record.sleep.naps)
      << long_record.sleep.naps << " naps against " << short_record.sleep.naps;
  const auto steps_per_nap = [](const local::Record& r) {
    return static_cast<double>(r.sleep.slept_steps) / static_cast<double>(r.sleep.naps);
  };
  EXPECT_GT(steps_per_nap(long_record), 3.0 * steps_per_nap(short_record))
      << steps_per_nap(long_record) << " steps skipped per nap (" << long_record.sleep.naps << " naps) against "
      << steps_per_nap(short_record) << " (" << short_record.sleep.naps << " naps)";
  const VecX radius = artifact::Reader(dir_ / "pile.h5", granular::sandpile_layout()).vector("/grains/radius");
  for (Eigen::Index i = 0; i < exact.rows(); ++i)
    EXPECT_LT((longer.row(i) - exact.row(i)).norm() / radius(i), 0.05) << "grain " << i;
}

// Issue 31, grain quiescence: a push sets the outermost grain of a pile at rest moving, and the pile
// turns the push into a twist about a contact that never dies (mu_t = 0): the full window's
// post-perigee swing in small (docs/local.md). The run that integrates the twisting grain with two
// rings of neighbours alone, the rest held still, ends with every grain within the issue's
// 0.05 radius of the run that integrates every grain, the same kinetic energy within 1 %, and
// integrates at most 0.7 of the grain-steps.
TEST_F(LocalStage, GrainQuiescenceIntegratesALastingTwistAloneAndAgreesWithTheExactRun) {
  const Twist twist = twist_after_a_push();
  local::Record exact_record, grain_record;
  const MatN3 exact = run_twist(twist, {}, exact_record), held = run_twist(twist, twist.grains, grain_record);
  ASSERT_GT(final_kinetic_J(exact_record), 1e3 * 1e-14) << "the twist lasts";
  expect_twist_agrees(twist, held, grain_record, exact, exact_record);
  const double grain_steps = grain_record.sleep.moving_grain_steps / (twist.free_grains() * twist.steps());
  EXPECT_LT(grain_steps, 0.7) << "the twisting grain's neighbourhood alone, once the pile is quiet";
  EXPECT_EQ(grain_record.sleep.slept_steps, 0) << "never quiet as a whole";
}

// Issue 31, the grain level: with a level of its own above the pile's share (kinetic_energy_J /
// free grains), grain quiescence integrates fewer neighbours of the twisting grain (at 100x the
// share: 236 736 grain-steps against 1 204 512, so asserted below half), and still ends within the
// issue's 0.05 radius of the exact run with its kinetic energy within 1 %.
TEST_F(LocalStage, AGrainLevelAboveThePilesShareIntegratesFewerGrainsAndStillAgrees) {
  const Twist twist = twist_after_a_push();
  local::Quiescence own_level = twist.grains;
  own_level.grain_kinetic_energy_J = 100.0 * twist.grains.kinetic_energy_J / twist.free_grains();
  local::Record exact_record, share_record, own_record;
  const MatN3 exact = run_twist(twist, {}, exact_record);
  (void)run_twist(twist, twist.grains, share_record);
  const MatN3 held = run_twist(twist, own_level, own_record);
  EXPECT_LT(own_record.sleep.moving_grain_steps, 0.5 * share_record.sleep.moving_grain_steps)
      << own_record.sleep.moving_grain_steps << " grain-steps against " << share_record.sleep.moving_grain_steps;
  expect_twist_agrees(twist, held, own_record, exact, exact_record);
}

// Issue 31, free spins: the push's lasting twist is a spin about the grain's one frictional
// contact's normal (mu_t = 0), which no contact feels (dem::free_spins). With keep_free_spins the
// looks leave it out, so the pile, quiet but for it, sleeps through most of the run where grain
// quiescence alone never lets it (the test above); the naps keep the twist, so the run ends with
// the exact run's kinetic energy within 1 % and every grain within the 0.05 radius.
TEST_F(LocalStage, KeptFreeSpinsLetAPileWithALastingTwistSleepAndEndAsTheExactRun) {
  const Twist twist = twist_after_a_push();
  local::Quiescence keeping = twist.grains;
  keeping.keep_free_spins = true;
  local::Record exact_record, kept_record;
  const MatN3 exact = run_twist(twist, {}, exact_record), kept = run_twist(twist, keeping, kept_record);
  ASSERT_GT(final_kinetic_J(exact_record), 1e3 * 1e-14) << "the twist lasts";
  EXPECT_GT(static_cast<double>(kept_record.sleep.slept_steps), 0.5 * Twist::steps())
      << "asleep for most of the run: " << kept_record.sleep.slept_steps << " steps skipped";
  expect_twist_agrees(twist, kept, kept_record, exact, exact_record);
}

// Issue 31: a run with grain quiescence resumed from a checkpoint taken while grains are held (its
// record written and read back) ends bit-identical to the run that went on.
TEST_F(LocalStage, GrainQuiescenceResumesBitIdenticallyFromACheckpointWithGrainsHeld) {
  const Twist twist = twist_after_a_push();
  std::optional<local::Checkpoint> taken;
  local::Record whole_run;
  const MatN3 went_on = run_twist(twist, twist.grains, whole_run, [&](dem::Simulation& sim, const local::Record& r) {
    if (!taken && !r.sleep.frozen.empty()) taken = local::Checkpoint{sim.export_state(), r, {}};
  });
  ASSERT_TRUE(taken) << "grains were held at a recording point";
  local::write_checkpoint(dir_ / "held.checkpoint.h5", *taken);
  const local::Checkpoint back = local::read_checkpoint(dir_ / "held.checkpoint.h5");
  EXPECT_EQ(back.record.sleep.frozen, taken->record.sleep.frozen);
  EXPECT_EQ(back.record.sleep.grain_quiet_looks, taken->record.sleep.grain_quiet_looks);
  local::Record resumed = back.record;
  const MatN3 again = run_twist(twist, twist.grains, resumed, {}, &back.state);
  EXPECT_EQ(again, went_on);
  EXPECT_EQ(resumed.sleep.moving_grain_steps, whole_run.sleep.moving_grain_steps);
  ASSERT_EQ(resumed.energy.size(), whole_run.energy.size());
  EXPECT_EQ(resumed.energy.back().energy_balance_J, whole_run.energy.back().energy_balance_J);
}

TEST_F(LocalStage, ResumeAfterAKillIsBitIdentical) {
  const std::string args = bin("tidepile-local") +
                           " --quiet --in sandpile=pile.h5 --in forcing=forcing.h5 --set start_distance=5.605"
                           " --set end_distance=5.605 --set hold=5 --set checkpoint_interval=0.3";
  ASSERT_EQ(sh(args + " --out reference.h5").exit_code, 0);
  kill_at_first_checkpoint(args, "resumed.h5");
  ASSERT_FALSE(fs::exists(dir_ / "resumed.h5")) << "the killed run should not have finished";
  ASSERT_TRUE(fs::exists(dir_ / "resumed.h5.checkpoint.h5"));
  // the checkpoint carries the run's provenance so far: its parameters and the wall time before the kill
  const artifact::Provenance before = artifact::Reader(dir_ / "resumed.h5.checkpoint.h5").provenance();
  EXPECT_NE(before.parameters_yaml.find("checkpoint_interval: 0.3"), std::string::npos) << before.parameters_yaml;
  EXPECT_GT(before.wall_time_s, 0.0);
  EXPECT_LT(before.wall_time_s, 2.0);
  std::string verbose = args;
  verbose.replace(verbose.find(" --quiet"), 8, "");
  const auto segment_start = std::chrono::steady_clock::now();
  const auto resumed = sh(verbose + " --out resumed.h5 --resume");
  const double segment_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - segment_start).count();
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming at step"), std::string::npos) << resumed.output;
  EXPECT_FALSE(fs::exists(dir_ / "resumed.h5.checkpoint.h5"));
  EXPECT_EQ(artifact::content_hash(dir_ / "reference.h5"), artifact::content_hash(dir_ / "resumed.h5"));
  // the resumed artifact reports the whole run's wall time: the segment before the kill (up to its
  // last checkpoint) and this one (its process, less the start-up before the stage's clock runs)
  const double whole_s = artifact::Reader(dir_ / "resumed.h5").provenance().wall_time_s;
  EXPECT_LE(whole_s, before.wall_time_s + segment_s);
  EXPECT_GT(whole_s, before.wall_time_s + segment_s - 0.5);
  const artifact::Reader out(dir_ / "reference.h5", local::local_layout());
  EXPECT_GT(out.vector("/series/time").size(), 10);
  // the slope of the driving F_E: during the hold, that of forcing.h5 at the window start
  const artifact::Reader forcing(dir_ / "forcing.h5");
  const VecX ft = forcing.vector("/time"), fslope = forcing.vector("/sites/p_y/slope");
  const double start = out.scalar("/window/start_time");
  const auto k = static_cast<Eigen::Index>(std::upper_bound(ft.data(), ft.data() + ft.size(), start) - ft.data()) - 1;
  const double expected = fslope(k) + (fslope(k + 1) - fslope(k)) * (start - ft(k)) / (ft(k + 1) - ft(k));
  EXPECT_NEAR(out.vector("/series/slope_angle")(0), expected, 1e-5);
  EXPECT_TRUE(fs::exists(dir_ / "reference.xdmf"));
}

// Issue 31: quiescence that never finds the pile quiet enough steps it in the chunks it looks
// between, and the run is bit-identical to the run without quiescence.
TEST_F(LocalStage, QuiescenceThatNeverSleepsIsBitIdenticalToNone) {
  const frames::SiteRecord field = tilting_field(pile_gravity_m_s2, 20.0 * rad_per_deg, 10.0);
  const frames::SiteInterpolant forcing(field);
  const local::Schedule schedule = local::make_schedule(1e-3, 30.0, 5.0, 10.0, 10.0, 0.0, 0.0, {});
  const auto final_state = [&](const local::Quiescence& q) {
    auto sim = pile_in_field(field, dem::RollingModel::constant_torque_held, 0.0, true, "pile.h5");
    local::Record record;
    local::run(
        *sim, schedule, {}, forcing, record, 1e9, [](const local::Record&) {}, 0, q);
    EXPECT_EQ(record.sleep.naps, 0);
    return sim->export_state();
  };
  const dem::RestartState none = final_state({}), never = final_state(quiescence(1e-300, 1e-4));
  EXPECT_EQ(none.position_m, never.position_m);
  EXPECT_EQ(none.velocity_m_s, never.velocity_m_s);
  EXPECT_EQ(none.spin_rad_s, never.spin_rad_s);
}

// Issue 31: a run with the quiet start and quiescence resumes after a kill to the same artifact:
// the checkpoint carries the quiet start's outcome and where the pile sleeps.
TEST_F(LocalStage, ResumeWithAQuietStartQuiescenceAndTheSettleIsBitIdentical) {
  const std::string args = bin("tidepile-local") +
                           " --quiet --in sandpile=pile.h5 --in forcing=forcing.h5 --set start_distance=5.62"
                           " --set end_distance=5.62 --set hold=5 --set checkpoint_interval=0.2"
                           " --set quiet_damping=0.1 --set quiescence_kinetic_energy=1e-14 --set grain_quiescence=true"
                           " --set wake_damping=20";
  ASSERT_EQ(sh(args + " --out quiet_reference.h5").exit_code, 0);
  kill_at_first_checkpoint(args, "quiet_resumed.h5");
  ASSERT_FALSE(fs::exists(dir_ / "quiet_resumed.h5")) << "the killed run should not have finished";
  ASSERT_TRUE(fs::exists(dir_ / "quiet_resumed.h5.checkpoint.h5"));
  ASSERT_EQ(sh(args + " --out quiet_resumed.h5 --resume").exit_code, 0);
  EXPECT_EQ(artifact::content_hash(dir_ / "quiet_reference.h5"), artifact::content_hash(dir_ / "quiet_resumed.h5"));
  const artifact::Reader out(dir_ / "quiet_reference.h5", local::local_layout());
  EXPECT_GT(out.scalar("/window/quiet_start_time"), 0.0);
  EXPECT_LE(out.scalar("/window/quiet_start_kinetic_energy"), 1e-14);
  EXPECT_LT(out.scalar("/summary/integrated_fraction"), 1.0);
  EXPECT_GT(out.scalar("/summary/naps"), 0.0);
}

// Issue 31: a no-flyby reference is its flyby run until the forcings part, quiet start included;
// taking the flyby run's quiet start over (--in quiet_start) gives the reference that damps its
// own, to the bit, and a quiet start of other parameters before step 0 is refused naming them.
TEST_F(LocalStage, AReferenceTakesOverItsFlybyRunsQuietStartBitIdentically) {
  const std::string args = bin("tidepile-local") +
                           " --quiet --in sandpile=pile.h5 --in forcing=forcing.h5 --set start_distance=5.62"
                           " --set end_distance=5.62 --set hold=5 --set quiet_damping=0.1";
  ASSERT_EQ(sh(args + " --out shared_flyby.h5").exit_code, 0);
  ASSERT_EQ(sh(args + " --set no_flyby=true --out own_reference.h5").exit_code, 0);
  // without --quiet: the log says which start it took (it damps nothing of its own)
  std::string loud = args;
  loud.erase(loud.find(" --quiet"), 8);
  const auto took = sh(loud + " --set no_flyby=true --in quiet_start=shared_flyby.h5 --out taken_reference.h5");
  ASSERT_EQ(took.exit_code, 0) << took.output;
  EXPECT_NE(took.output.find("quiet start taken over from shared_flyby.h5"), std::string::npos) << took.output;
  EXPECT_EQ(took.output.find("damped at"), std::string::npos) << took.output;
  const artifact::Reader own(dir_ / "own_reference.h5", local::local_layout()),
      taken(dir_ / "taken_reference.h5", local::local_layout());
  EXPECT_GT(own.scalar("/window/quiet_start_time"), 0.0);
  for (const std::string path : {"/final/position", "/final/velocity", "/final/spin", "/quiet_start/state/position",
                                 "/quiet_start/state/pair_tangential_spring"})
    EXPECT_EQ(own.matrix(path), taken.matrix(path)) << path;
  for (const std::string path : {"/series/kinetic_translational", "/series/kinetic_rotational",
                                 "/series/energy_balance", "/quiet_start/outcome"})
    EXPECT_EQ(own.vector(path), taken.vector(path)) << path;
  for (const std::string path : {"/window/quiet_start_time", "/window/quiet_start_kinetic_energy",
                                 "/summary/hold_max_kinetic_energy", "/summary/max_displacement"})
    EXPECT_EQ(own.scalar(path), taken.scalar(path)) << path;
  // the flyby run and its reference part after the quiet start: their windows differ
  EXPECT_NE(artifact::Reader(dir_ / "shared_flyby.h5", local::local_layout()).matrix("/final/position"),
            own.matrix("/final/position"));
  const auto refused = sh(args + " --set quiet_kinetic_energy=1e-15 --in quiet_start=shared_flyby.h5 --out other.h5");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("shared_flyby.h5"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("quiet_kinetic_energy: 1.0e-15"), std::string::npos) << refused.output;
  const auto without = sh(args +
                          " --set quiet_damping=0 --set no_flyby=true --in quiet_start=own_reference.h5"
                          " --out none.h5");
  EXPECT_EQ(without.exit_code, 2) << without.output;
  // the fingerprint names the code by its identity (--version's second line), not by its version
  // label: a rebuild of the same code at another commit takes the quiet start over
  const auto version = sh(bin("tidepile-local") + " --version");
  const auto code = version.output.find("code ");
  ASSERT_NE(code, std::string::npos) << version.output;
  const std::string identity = version.output.substr(code + 5, version.output.find('\n', code) - code - 5);
  const std::string fingerprint = own.string("/quiet_start/fingerprint");
  EXPECT_EQ(fingerprint.substr(0, fingerprint.find('\n')), "code: " + identity) << fingerprint;
}

// Issue 29, item 12: a checkpoint whose step lies beyond the run's end (its stamp matches: the
// parameters and inputs are the run's) is refused, not resumed into a truncated output.
TEST_F(LocalStage, ACheckpointPastTheRunsEndIsRefused) {
  const std::string args = bin("tidepile-local") +
                           " --quiet --in sandpile=pile.h5 --in forcing=forcing.h5 --set start_distance=5.605"
                           " --set end_distance=5.605 --set hold=5 --set checkpoint_interval=0.3";
  kill_at_first_checkpoint(args, "beyond.h5");
  ASSERT_TRUE(fs::exists(dir_ / "beyond.h5.checkpoint.h5"));
  ASSERT_EQ(sh("/usr/bin/python3 -c \"import h5py; f = h5py.File('beyond.h5.checkpoint.h5', 'r+'); "
               "f['state/step'][0] = 10**12; f.close()\" && " +
               tidepile::testing::reseal("beyond.h5.checkpoint.h5"))
                .exit_code,
            0);
  tidepile::testing::expect_refused(
      "cd " + dir_.string() + " && " + args + " --out beyond.h5 --resume",
      "beyond.h5.checkpoint.h5: '/state/step': found 1000000000000, expected a step of this run");
  EXPECT_FALSE(fs::exists(dir_ / "beyond.h5"));
}

// Issue 29, item 15: a hold of 1e15 s grew the schedule until the machine ran out of memory; it is
// refused at once with the run's size.
TEST_F(LocalStage, ARunTooLongToRecordIsRefusedAtOnce) {
  tidepile::testing::expect_refused("cd " + dir_.string() + " && " + bin("tidepile-local") +
                                        " --quiet --in sandpile=pile.h5 --in forcing=forcing.h5 --set hold=1e15"
                                        " --out endless.h5",
                                    "'hold, start_distance, end_distance': found a run of 1e+15 s");
}

// Issue 31: the settle after a wake and a grain level need a pile that can sleep; without
// quiescence they are refused (exit 2, naming the key), not silently ignored.
TEST_F(LocalStage, ASettleOrAGrainLevelWithoutQuiescenceIsRefused) {
  for (const auto& [setting, found] : {std::pair{"wake_damping=20", "'wake_damping': found 20"},
                                       std::pair{"grain_kinetic_energy=1e-18", "'grain_kinetic_energy': found 1e-18"},
                                       std::pair{"keep_free_spins=true", "'keep_free_spins': found true"}})
    tidepile::testing::expect_refused("cd " + dir_.string() + " && " + bin("tidepile-local") +
                                          " --quiet --in sandpile=pile.h5 --in forcing=forcing.h5 --set " + setting +
                                          " --out refused.h5",
                                      found);
}

// The pile starts with the springs its build left (sandpile.h5 /contacts), not unloaded ones.
TEST_F(LocalStage, ContactsStartWithTheBuildsSprings) {
  const std::string args = bin("tidepile-local") +
                           " --in sandpile=pile.h5 --in forcing=forcing.h5 --set start_distance=5.605"
                           " --set end_distance=5.605 --set hold=1 --out loaded.h5";
  const auto r = sh(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const artifact::Reader pile(dir_ / "pile.h5", granular::sandpile_layout());
  const auto contacts = pile.vector<std::int64_t>("/contacts/id_p").size();
  EXPECT_GT(contacts, 40);
  EXPECT_NE(r.output.find(std::to_string(contacts) + " contacts start with the build's springs"), std::string::npos)
      << r.output;
  const auto cold = sh(args + " --set loaded_contacts=false");
  EXPECT_EQ(cold.output.find("contacts start with"), std::string::npos) << cold.output;
}

// The stage rebuilds the build's scene: the floor plane and the floor spheres keep the ground
// material (gravel) they were built on, not the pile's. A frictionless pile then stands in a
// reference run; on a frictionless floor (the stage before 2026-12-13) its base slid outwards: 21
// of these 40 grains moved, the farthest by 108 radii, in the same run with the perigee workflow's
// forcing.
TEST_F(LocalStage, ReferenceRunKeepsASmoothPileOnItsBuildsFloor) {
  const artifact::Reader pile(dir_ / "smooth.h5", granular::sandpile_layout());
  EXPECT_EQ(pile.string("/material/floor"), "ground");
  EXPECT_EQ(pile.string("/material/ground"), "gravel");
  const auto r = sh(bin("tidepile-local") +
                    " --quiet --in sandpile=smooth.h5 --in forcing=forcing.h5 --set start_distance=5.62"
                    " --set end_distance=5.62 --set hold=100 --set no_flyby=true --out smooth-reference.h5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const artifact::Reader out(dir_ / "smooth-reference.h5", local::local_layout());
  EXPECT_EQ(out.scalar("/summary/displaced_grains"), 0.0);
  EXPECT_LT(out.scalar("/summary/max_displacement_over_radius"), 0.01);
}

TEST_F(LocalStage, AResumeWithOtherParametersIsRefused) {
  const std::string args = bin("tidepile-local") +
                           " --quiet --in sandpile=pile.h5 --in forcing=forcing.h5 --set start_distance=5.605"
                           " --set end_distance=5.605 --set checkpoint_interval=0.3";
  kill_at_first_checkpoint(args + " --set hold=5", "other.h5");
  ASSERT_TRUE(fs::exists(dir_ / "other.h5.checkpoint.h5"));
  const auto r = sh(args + " --set hold=6 --out other.h5 --resume");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("a checkpoint of another run"), std::string::npos) << r.output;
}

// Issue 29, items 6, 7 and 14: a pile whose per-grain datasets disagree in length, that has no
// free grain, or whose values are not finite is refused with exit 2, naming the file and the
// dataset (it crashed or read past an array's end). The copies are edited with h5py.
TEST_F(LocalStage, ATamperedPileIsRefusedNamingTheDataset) {
  const auto tamper = [&](const std::string& name, const std::string& edit) {
    const std::string script =
        "import h5py, shutil\n"
        "shutil.copy('pile.h5', '" +
        name +
        "')\n"
        "f = h5py.File('" +
        name +
        "', 'r+')\n"
        "def replace(path, data):\n"
        "    attrs = dict(f[path].attrs); del f[path]; f[path] = data\n"
        "    for k, v in attrs.items(): f[path].attrs[k] = v\n" +
        edit + "\nf.close()\n";
    std::ofstream(dir_ / (name + ".py")) << script;
    ASSERT_EQ(sh("/usr/bin/python3 " + name + ".py && " + tidepile::testing::reseal(name)).exit_code, 0) << script;
  };
  tamper("short.h5", "replace('grains/mass', f['grains/mass'][:-1])");
  tamper("floor_only.h5", "replace('grains/fixed', f['grains/fixed'][:] * 0 + 1)");
  tamper("nan.h5", "p = f['grains/position'][:]; p[3, 1] = float('nan'); replace('grains/position', p)");
  const std::string local = bin("tidepile-local") +
                            " --quiet --in forcing=forcing.h5 --set start_distance=5.605"
                            " --set end_distance=5.605 --set hold=5";
  for (const auto& [file, expected] : std::vector<std::pair<std::string, std::string>>{
           {"short.h5",
            "'/grains/mass': found 242 rows, expected the 243 rows of /grains/position (both are 'grains' rows)"},
           {"floor_only.h5", "'/grains/fixed': found no free grain"},
           {"nan.h5", "'/grains/position': found nan at element 10, expected finite values"}}) {
    tidepile::testing::expect_refused(
        "cd " + dir_.string() + " && " + local + " --in sandpile=" + file + " --out from-" + file,
        file + ": " + expected);
  }
}
