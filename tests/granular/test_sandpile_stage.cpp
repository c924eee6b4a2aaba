// tidepile-sandpile end to end on a small pile (N = 200, a small low funnel): determinism, the
// pile's geometry and contacts checked from the artifact's own arrays, the funnel rising with the
// pile, settling, the error path, the ordering of the slope angle across the SPEC materials, the
// frictionless pile staying on the floor disk, and the energy ledger.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/granular/layout.hpp"

namespace {
using namespace tidepile;
using tidepile::testing::bin;
using tidepile::testing::run_process;

/// A small pile: the parameters are the test's, the settling criterion is the stage's default.
const std::string kSmallPile =
    " --quiet --set free_grains=200 --set floor_radius=0.4 --set outlet_height=0.08 --set outlet_radius=0.08"
    " --set top_radius=0.15 --set cone_height=0.12 --set max_time=2500";
constexpr double kSettleThresholdJ = 1e-10;  // the stage's default settle_kinetic_energy

/// Piles shared by the tests of one build of the stage (each test runs in its own process): keyed by
/// the executable's modification time, so a rebuilt stage builds them afresh. Two tests building the
/// same pile at once is harmless: artifacts are renamed into place whole and are deterministic.
std::filesystem::path scratch() {
  static const auto dir = [] {
    const auto stamp = std::filesystem::last_write_time(bin("tidepile-sandpile")).time_since_epoch().count();
    auto d = std::filesystem::temp_directory_path() / ("tidepile-sandpile-tests-" + std::to_string(stamp));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Builds (once per name) a pile with extra settings and returns its path.
std::filesystem::path pile(const std::string& name, const std::string& settings) {
  const auto out = scratch() / (name + ".h5");
  if (!std::filesystem::exists(out)) {
    // Passive OpenMP waiting: on a machine busy with other jobs, spinning barriers make the
    // 2-thread runs minutes instead of seconds (measured); results do not depend on it.
    const auto made = run_process("OMP_WAIT_POLICY=passive " + bin("tidepile-sandpile") + kSmallPile + settings +
                                  " --out " + out.string());
    EXPECT_EQ(made.exit_code, 0) << made.output;
  }
  return out;
}

std::filesystem::path gravel() { return pile("gravel-1t", " --set material=gravel --threads 1"); }
std::filesystem::path smooth() { return pile("smooth", " --set material=smooth --threads 1"); }

/// Ledger drift over the energy turned over, as the artifact records it.
double relative_ledger_error(const artifact::Reader& r) {
  return r.scalar("/build/energy_balance_error") / r.scalar("/build/energy_turnover");
}

TEST(Sandpile, SameSeedIsBitIdenticalOnOneAndTwoThreadsAnotherSeedDiffers) {
  const auto one = gravel();
  const auto two = pile("gravel-2t", " --set material=gravel --threads 2");
  const auto other = pile("gravel-seed2", " --set material=gravel --set seed=2 --threads 1");
  EXPECT_EQ(artifact::content_hash(one), artifact::content_hash(two));
  EXPECT_NE(artifact::content_hash(one), artifact::content_hash(other));
}

TEST(Sandpile, GrainsLieAboveTheFloorAndInsideTheDisk) {
  const artifact::Reader r(gravel(), granular::sandpile_layout());
  const auto x = r.matrix<double>("/grains/position");
  const auto radius = r.vector<double>("/grains/radius");
  const auto fixed = r.vector<std::uint8_t>("/grains/fixed");
  const double disk = r.scalar("/floor/disk_radius");
  ASSERT_EQ(r.scalar("/summary/free_grains"), 200.0);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    EXPECT_LE(std::hypot(x(i, 0), x(i, 1)), disk) << "grain " << i;
    // On the plane or on the floor: the bottom may dip into the plane by at most the overlap bound.
    EXPECT_GE(x(i, 2) - radius(i), -0.01 * radius(i)) << "grain " << i;
    if (!fixed(i)) {
      EXPECT_GT(x(i, 2), radius(i)) << "free grain " << i << " is not above the floor layer's base";
    }
  }
}

TEST(Sandpile, LargestOverlapBelowOnePercentOfTheRadius) {
  const artifact::Reader r(gravel(), granular::sandpile_layout());
  const auto x = r.matrix<double>("/grains/position");
  const auto radius = r.vector<double>("/grains/radius");
  const auto fixed = r.vector<std::uint8_t>("/grains/fixed");
  double worst = 0;  // all pairs, brute force: independent of the stage's cell search
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (Eigen::Index j = i + 1; j < x.rows(); ++j) {
      if (fixed(i) && fixed(j)) continue;
      const double overlap = radius(i) + radius(j) - (x.row(i) - x.row(j)).norm();
      worst = std::max(worst, overlap / std::min(radius(i), radius(j)));
    }
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(r.scalar("/summary/max_overlap_fraction"), worst, 1e-12);
}

TEST(Sandpile, KineticEnergyBelowTheThreshold) {
  const artifact::Reader r(gravel(), granular::sandpile_layout());
  const auto v = r.matrix<double>("/grains/velocity");
  const auto mass = r.vector<double>("/grains/mass");
  const auto fixed = r.vector<std::uint8_t>("/grains/fixed");
  double kinetic = 0, free = 0;
  for (Eigen::Index i = 0; i < v.rows(); ++i)
    if (!fixed(i)) {
      kinetic += 0.5 * mass(i) * v.row(i).squaredNorm();
      free += 1;
    }
  EXPECT_LT(kinetic / free, kSettleThresholdJ);
  EXPECT_GT(r.scalar("/summary/coordination_number"), 1.0);
}

std::filesystem::path glass_beads() { return pile("glass_beads", " --set material=glass_beads --threads 1"); }

// The test scene's glass-bead pile grows above the funnel's 8 cm outlet: the funnel rises with it, every
// grain leaves through the funnel, and the outlet ends a low height above the pile top, measured from
// the artifact's positions (the funnel drained, so no grain reaches above the outlet).
TEST(Sandpile, FunnelRisesWithThePileAndEveryGrainLeavesThroughIt) {
  const artifact::Reader r(glass_beads(), granular::sandpile_layout());
  const auto x = r.matrix<double>("/grains/position");
  const auto radius = r.vector<double>("/grains/radius");
  const auto fixed = r.vector<std::uint8_t>("/grains/fixed");
  double top = 0;
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    if (!fixed(i)) top = std::max(top, x(i, 2) + radius(i));
  const double lifts = r.scalar("/build/funnel_lifts");
  const double step = r.scalar("/build/funnel/lift_step");
  const double outlet = r.scalar("/build/funnel/outlet_height");
  EXPECT_EQ(r.scalar("/build/funnel/initial_outlet_height"), 0.08);  // the test scene's
  EXPECT_GT(top, 0.08 + step) << "the scene must make the pile grow above the initial outlet";
  EXPECT_GE(lifts, 1.0);
  EXPECT_NEAR(outlet, 0.08 + lifts * step, 1e-12);
  EXPECT_EQ(r.scalar("/build/released_through_funnel"), 200.0);
  EXPECT_EQ(r.string("/build/pour_end").rfind("all grains released and the funnel drained", 0), 0u);
  EXPECT_LE(top, outlet);
  // A lift happens only with the resting pile's top within one lattice spacing, 2 r_max (1 + gap)
  // = 3.85 cm for the default radii, of the outlet: the outlet ends at most a step above that.
  EXPECT_LE(outlet - top, step + 2.0 * 0.0175 * 1.1);
}

TEST(Sandpile, NotSettledIsExitTwoWithTheEnergyAndNoArtifact) {
  const auto out = scratch() / "unsettled.h5";
  const auto run = run_process(bin("tidepile-sandpile") + kSmallPile +
                               " --set material=gravel --set max_time=50 --threads 1 --out " + out.string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("did not settle"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("kinetic energy per grain"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// Killed during the pour (a checkpoint every 0.3 s of wall time) and resumed, the build ends with
// the pile of an uninterrupted one, to the bit; checkpoints themselves change nothing.
TEST(Sandpile, ResumeAfterAKillDuringThePourIsBitIdentical) {
  const auto out = scratch() / "resumed.h5";
  const auto checkpoint = scratch() / "resumed.h5.checkpoint.h5";
  std::filesystem::remove(out);  // the scratch piles outlive a test run: start from nothing
  std::filesystem::remove(checkpoint);
  const std::string args = bin("tidepile-sandpile") + kSmallPile +
                           " --set material=gravel --threads 1 --set checkpoint_interval=0.3 --out " + out.string();
  run_process("timeout -s KILL 3 " + args);
  ASSERT_FALSE(std::filesystem::exists(out)) << "the killed build should not have finished";
  ASSERT_TRUE(std::filesystem::exists(checkpoint));
  EXPECT_EQ(artifact::Reader(checkpoint).vector<std::int64_t>("/build/counts")(0), 0) << "killed after the pour";
  const double wall_before_kill_s = artifact::Reader(checkpoint).provenance().wall_time_s;
  EXPECT_GT(wall_before_kill_s, 0.0);
  const auto segment_start = std::chrono::steady_clock::now();
  const auto resumed = run_process(args + " --resume");
  const double segment_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - segment_start).count();
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_FALSE(std::filesystem::exists(checkpoint));
  const artifact::Reader a(gravel(), granular::sandpile_layout()), b(out, granular::sandpile_layout());
  for (const char* path : {"/grains/position", "/grains/velocity", "/grains/spin", "/contacts/tangential_spring"})
    EXPECT_EQ(a.matrix(path), b.matrix(path)) << path;
  for (const char* path : {"/build/time", "/build/kinetic_energy", "/build/ledger_drift"})
    EXPECT_EQ(a.vector(path), b.vector(path)) << path;
  EXPECT_EQ(a.scalar("/build/funnel_lifts"), b.scalar("/build/funnel_lifts"));
  // the whole build's wall time: the first segment up to its last checkpoint, and this one. The
  // second segment's own time is segment_s less the process's start and exit, which are allowed
  // a quarter of it (they are several times longer under ASan) and half a second.
  EXPECT_LE(b.provenance().wall_time_s, wall_before_kill_s + segment_s);
  EXPECT_GT(b.provenance().wall_time_s, wall_before_kill_s + 0.75 * segment_s - 0.5);
}

// The floor spheres' material: /material/floor, or for a pile written before it existed the
// build's floor_material parameter in its provenance; a file with neither is refused.
TEST(SandpileLayout, FloorMaterialFromTheDatasetOrTheBuildsParameters) {
  const auto write = [](const std::string& name, const std::string& floor, const std::string& parameters) {
    const auto path = scratch() / name;
    const artifact::Layout layout{"test.floor", 1, "", {{"/material/floor", artifact::DType::str, {}, "", "", false}}};
    artifact::Writer w(path, layout);
    if (!floor.empty()) w.write_string("/material/floor", floor);
    w.commit(artifact::Provenance{"test", "", parameters, {}, 0.0, 1, {}});
    return path;
  };
  EXPECT_TRUE(granular::floor_of_ground_material(artifact::Reader(write("a.h5", "ground", "floor_material: pile\n"))));
  EXPECT_FALSE(granular::floor_of_ground_material(artifact::Reader(write("b.h5", "pile", ""))));
  EXPECT_FALSE(granular::floor_of_ground_material(artifact::Reader(write("c.h5", "", "floor_material: pile\n"))));
  EXPECT_TRUE(granular::floor_of_ground_material(artifact::Reader(write("d.h5", "", "floor_material: ground\n"))));
  EXPECT_THROW(granular::floor_of_ground_material(artifact::Reader(write("e.h5", "", "material: smooth\n"))),
               InputError);
  EXPECT_TRUE(granular::floor_of_ground_material(artifact::Reader(gravel())));  // what the stage writes
}

TEST(SandpileMaterials, SlopeAngleOrdersSmoothBelowGlassBeadsBelowGravel) {
  const auto slope = [](const std::filesystem::path& path) {
    return artifact::Reader(path, granular::sandpile_layout()).scalar("/summary/slope_angle_deg");
  };
  const double theta_gravel = slope(gravel());
  const double theta_glass = slope(glass_beads());
  const double theta_smooth = slope(smooth());
  EXPECT_LT(theta_smooth, theta_glass);
  EXPECT_LT(theta_glass, theta_gravel);
}

// The frictionless pile (mu_s = mu_r = 0, eps_n = 0.95) used to spread into a single layer far over
// the floor's edge; on a floor of the ground material it is a low mound inside the disk.
TEST(SandpileMaterials, SmoothPileIsAMoundThatStaysOnTheFloorDisk) {
  const artifact::Reader r(smooth(), granular::sandpile_layout());
  const auto x = r.matrix<double>("/grains/position");
  const auto radius = r.vector<double>("/grains/radius");
  const auto fixed = r.vector<std::uint8_t>("/grains/fixed");
  const double disk = r.scalar("/floor/disk_radius");
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    if (fixed(i)) continue;
    EXPECT_LT(std::hypot(x(i, 0), x(i, 1)), disk) << "free grain " << i << " ran off the floor disk";
    // Resting on the floor spheres, not on the plane beside them (centre height = radius there).
    EXPECT_GT(x(i, 2), 1.1 * radius(i)) << "free grain " << i << " lies on the plane";
  }
  // More than a monolayer: the top stands over two mean diameters above the floor top.
  EXPECT_GT(r.scalar("/summary/height"), 4.0 * r.scalar("/radii/mean"));
}

// The ledger (kinetic + springs + dissipated - external work) closes for gravel: the drift the
// artifact records is small against the energy turned over, and the history ends on it.
TEST(Sandpile, GravelEnergyLedgerClosesWithinThreePercent) {
  const artifact::Reader r(gravel(), granular::sandpile_layout());
  EXPECT_LT(relative_ledger_error(r), 0.03);
  const auto drift = r.vector<double>("/build/ledger_drift");
  EXPECT_LE(std::abs(drift(drift.size() - 1)), r.scalar("/build/energy_balance_error") * (1 + 1e-12));
  EXPECT_GT(r.scalar("/build/energy_turnover"), 0.0);
}

// The smooth pile's ledger closes too. (It drifted by ~12 % while the engine booked the trial
// spring's work at the zero Coulomb limit of μ_s = 0 as friction: docs/physics.md.)
TEST(SandpileMaterials, SmoothEnergyLedgerClosesWithinThreePercent) {
  const artifact::Reader r(smooth(), granular::sandpile_layout());
  EXPECT_LT(relative_ledger_error(r), 0.03);
}

}  // namespace
