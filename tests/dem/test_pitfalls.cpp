// The pitfalls of SPEC §4 other codes fell into: energy gained at grazing frictional impacts,
// tangential history from inconsistent half-steps, restarts that lose the contact history;
// and bit-identical results for any thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <tuple>

#include "dem_scenes.hpp"
#include "tidepile/core/rng.hpp"

using namespace tidepile;
using namespace tidepile::dem;
using namespace tidepile::dem::test;

namespace {
double total_kinetic(const Simulation& sim) { return sim.energies().kinetic(); }
}  // namespace

// Elastic normal (ε_n = 1), undamped tangential spring (ε_t = 1), μ_s = 0.5: a grazing impact may
// lose energy to the slider or to the spring energy left at separation, but never gain any. The
// slack 1e-7 is above the leapfrog error of the elastic normal part alone at dt = t_c/1000 (~1e-9).
TEST(Pitfalls, GrazingFrictionalImpactGainsNoEnergy) {
  const Material m = custom_material(0.5, 0, 0, 1.0, 1.0, 83.3, 23.8);
  const double t_c = contact_duration_s(m.k_n_kg_s2, sphere_mass_kg() / 2, 1.0);
  for (double impact_parameter : {0.1, 0.5, 0.8, 0.95, 0.99}) {
    for (bool spinning : {false, true}) {
      Particles p;
      const double b = impact_parameter * 2 * radius_m;
      p.add(1, Vec3(0, 0, 0), radius_m, sphere_mass_kg(), 0, false);
      p.add(2, Vec3(-std::sqrt(4.0 * radius_m * radius_m - b * b) - 2e-4, b, 0), radius_m, sphere_mass_kg(), 0, false);
      p.velocity_m_s[1] = Vec3(0.01, 0, 0);
      if (spinning) p.spin_rad_s[1] = Vec3(0.2, 0.5, 3.0);
      Simulation sim(std::move(p), {m}, open_config(t_c / 1000));
      const double before = total_kinetic(sim);
      sim.step(static_cast<std::int64_t>((0.02 + 2 * t_c) / (t_c / 1000)));  // well past separation
      EXPECT_EQ(sim.neighbour_stats().pair_contacts, 0u);
      EXPECT_LE(total_kinetic(sim) / before - 1, 1e-7) << "b = " << impact_parameter << " spin " << spinning;
    }
  }
  // the same against a wall, obliquely
  for (double angle_deg : {10.0, 45.0, 80.0, 89.0}) {
    auto sim = sphere_on_plane(m, 0.0, t_c / 1000);
    Particles& p = sim->particles_mut();
    p.position_m[0].z() = radius_m + 1e-4;
    const double a = angle_deg * rad_per_deg;
    p.velocity_m_s[0] = 0.01 * Vec3(std::sin(a), 0, -std::cos(a));
    p.spin_rad_s[0] = Vec3(1.0, -2.0, 0.5);
    const double before = total_kinetic(*sim);
    sim->step(static_cast<std::int64_t>(4 * t_c / (t_c / 1000)));
    EXPECT_EQ(sim->neighbour_stats().wall_contacts, 0u);
    EXPECT_LE(total_kinetic(*sim) / before - 1, 1e-7) << "angle " << angle_deg;
  }
}

// A sphere held by friction (stick) on a plane and nudged sideways oscillates on the tangential
// spring. The spring advances with the half-step contact displacement (the one the drift made),
// so this oscillator is integrated like a leapfrog position and keeps its energy; history built
// from velocities of another half step damps it by a factor (1 − (ω dt)²/2) per step.
TEST(Pitfalls, TangentialHistoryFromConsistentHalfSteps) {
  const double k_n = 1e4;
  const Material m = custom_material(10.0, 0, 0, 1.0, 1.0, k_n, 2.0 / 7.0 * k_n);
  const double dt = contact_duration_s(k_n, sphere_mass_kg(), 1.0) / 30;
  auto sim = sphere_on_plane(m, 9.81, dt);
  sim->particles_mut().velocity_m_s[0] = Vec3(1e-3, 0, 0);
  sim->step(0);
  const double e0 = sim->energies().balance();
  const double oscillation = 0.5 * sphere_mass_kg() * 1e-6;  // the energy given to the oscillator
  sim->step(20000);                                          // ~ 600 tangential periods
  EXPECT_LT(std::abs(sim->energies().balance() - e0), 1e-2 * oscillation);
  EXPECT_GT(sim->energies().spring_tangential_J + sim->energies().kinetic(), 0.5 * oscillation);
}

namespace {
/// A periodic bed of 640 grains over a floor whose lowest layer is fixed on a checkerboard, gravel
/// with twisting, settling under gravity: every code path (pairs, fixed grains, walls,
/// friction parts, rebuilds).
/// With a moving_material the moving grains are of that named material (with the gravel's
/// stiffness and ε_n, so they settle as fast), the fixed ones gravel: two materials, mixed pairs.
/// The bed's particle order: as built (layer by layer), the engine's (engine_order), or shuffled (every
/// grain's neighbours spread over the index range, so each thread's rows read the other's grains).
enum class BedOrder { built, engine, shuffled };

std::unique_ptr<Simulation> busy_bed(
    RollingModel rolling = RollingModel::constant_torque, BedOrder order = BedOrder::built,
    KernelIsa isa = KernelIsa::best_available, std::optional<double> critical_speed_m_s = std::nullopt,
    const std::string& moving_material = "",
    std::size_t branch_free_scan_min_pairs = SimulationConfig{}.branch_free_scan_min_pairs, bool floor_plane = true,
    bool merged_region = true, double skin_m = 2e-3) {
  Rng rng(2029);
  Particles p;
  const double box = 0.2;
  const int per_side = 8;
  const double spacing = box / per_side;
  std::int64_t id = 0;
  for (int layer = 0; layer < 10; ++layer) {
    for (int ix = 0; ix < per_side; ++ix) {
      for (int iy = 0; iy < per_side; ++iy) {
        // without the plane every floor sphere is fixed: the hollows between them hold the grains
        const bool fixed = layer == 0 && ((ix + iy) % 2 == 0 || !floor_plane);
        const double r = fixed ? 0.011 : rng.uniform(0.009, 0.0115);
        const Vec3 x((ix + 0.5) * spacing + rng.uniform(-1e-3, 1e-3), (iy + 0.5) * spacing + rng.uniform(-1e-3, 1e-3),
                     (fixed ? 0.011 : 0.0116) + layer * 0.0232);
        const int material = !moving_material.empty() && !fixed ? 1 : 0;
        const std::size_t i = p.add_with_density(id++, x, r, density_kg_m3, material, fixed);
        if (!fixed) p.velocity_m_s[i] = 0.01 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 0));
      }
    }
  }
  if (order == BedOrder::engine) p = reordered(p, engine_order(p));
  if (order == BedOrder::shuffled) {
    std::vector<std::size_t> permutation(p.size());
    for (std::size_t k = 0; k < permutation.size(); ++k) permutation[k] = k;
    for (std::size_t k = permutation.size() - 1; k > 0; --k)
      std::swap(permutation[k], permutation[rng.next() % (k + 1)]);
    p = reordered(p, permutation);
  }
  Material m = material_by_name("gravel");
  m.mu_t = 0.05;
  m.k_n_kg_s2 *= 100;  // overlaps ≤ 2% at the impact speeds of this drop
  m.k_t_kg_s2 *= 100;
  SimulationConfig config =
      open_config(contact_duration_s(m.k_n_kg_s2, sphere_mass_kg(0.009) / 2, m.eps_n) / 30, skin_m);
  config.box = Box{true, true, Vec3::Zero(), Vec3(box, box, 0)};
  config.rolling_model = rolling;
  config.kernel_isa = isa;
  config.critical_speed_m_s = critical_speed_m_s;
  config.branch_free_scan_min_pairs = branch_free_scan_min_pairs;
  config.merged_region = merged_region;
  std::vector<Material> materials{m};
  if (!moving_material.empty()) {
    Material moving = material_by_name(moving_material);
    moving.k_n_kg_s2 = m.k_n_kg_s2, moving.k_t_kg_s2 = m.k_t_kg_s2, moving.eps_n = m.eps_n;
    materials.push_back(moving);
  }
  auto sim = std::make_unique<Simulation>(std::move(p), materials, config);
  if (floor_plane) sim->add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
  sim->add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -0.2)));
  return sim;
}

bool bit_identical(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

struct ThreadCount {
  explicit ThreadCount(int n) : saved(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(saved); }
  int saved;
};
}  // namespace

TEST(Determinism, OneAndTwoThreadsBitIdenticalAfter10000Steps) {
  std::vector<std::unique_ptr<Simulation>> runs;
  for (int threads : {1, 2}) {
    ThreadCount scope(threads);
    runs.push_back(busy_bed());
    runs.back()->step(10000);
  }
  const Particles& a = runs[0]->particles();
  const Particles& b = runs[1]->particles();
  EXPECT_GT(runs[0]->neighbour_stats().rebuilds, 1);
  EXPECT_GT(runs[0]->neighbour_stats().pair_contacts, 100u);
  EXPECT_TRUE(bit_identical(a.position_m, b.position_m));
  EXPECT_TRUE(bit_identical(a.velocity_m_s, b.velocity_m_s));
  EXPECT_TRUE(bit_identical(a.spin_rad_s, b.spin_rad_s));
  EXPECT_EQ(runs[0]->energies().dissipated_J, runs[1]->energies().dissipated_J);
}

// The Verlet skin decides which pairs beyond contact are listed, and when the list is rebuilt, but
// no sum: a pair that does not touch adds nothing, and the touching ones are summed in the same
// order whatever else is listed. So a smaller skin (a shorter scan, more rebuilds) gives the same
// bits, which is what lets a stage pick its skin for speed alone (docs/BENCHMARKS.md).
TEST(Determinism, TheVerletSkinChangesNoBit) {
  std::vector<std::unique_ptr<Simulation>> runs;
  for (const double skin_m : {2e-3, 2e-4}) {
    runs.push_back(busy_bed(RollingModel::constant_torque, BedOrder::built, KernelIsa::best_available, std::nullopt, "",
                            SimulationConfig{}.branch_free_scan_min_pairs, true, true, skin_m));
    runs.back()->step(4000);
  }
  EXPECT_GT(runs[1]->neighbour_stats().rebuilds, 2 * runs[0]->neighbour_stats().rebuilds);
  EXPECT_LT(runs[1]->neighbour_stats().pairs_in_list, runs[0]->neighbour_stats().pairs_in_list);
  const Particles& a = runs[0]->particles();
  const Particles& b = runs[1]->particles();
  EXPECT_TRUE(bit_identical(a.position_m, b.position_m));
  EXPECT_TRUE(bit_identical(a.velocity_m_s, b.velocity_m_s));
  EXPECT_TRUE(bit_identical(a.spin_rad_s, b.spin_rad_s));
  EXPECT_EQ(runs[0]->energies().dissipated_J, runs[1]->energies().dissipated_J);
}

// The pair kernel's lane copies (AVX2: 4 contacts at once, AVX-512: 8) do the baseline's
// operations in the same order: the same bed gives the same bits with any of them. The beds: gravel
// with twisting for each rolling model (one material); glass beads on the gravel floor (two
// materials gathered per lane, glass–glass pairs without a tangential dashpot: ε_t = 1); smooth
// grains on it, whose frictionless pairs keep the scene on the scalar rows. The lanes scan the list
// with a branch on the touching test and, forced here, without one. The kicks of consecutive grains
// run on the same lanes (kick_lanes.inc: the periodic wrap; the friction torque's work for the
// constant-torque models; the critical-speed limiter in two of the beds).
TEST(Determinism, LaneAndBaselineKernelsBitIdentical) {
  struct Case {
    RollingModel rolling;
    std::string moving_material;
    bool on_lanes;
    std::optional<double> critical_speed_m_s;
  };
  for (const Case& c :
       {Case{RollingModel::constant_torque, "", true, std::nullopt},
        Case{RollingModel::spring_dashpot_slider, "", true, std::nullopt},
        Case{RollingModel::constant_torque_held, "", true, 1e-3}, Case{RollingModel::constant_torque, "", true, 1e-3},
        Case{RollingModel::constant_torque_held, "glass_beads", true, std::nullopt},
        Case{RollingModel::constant_torque, "smooth", false, std::nullopt}}) {
    SCOPED_TRACE("moving material '" + c.moving_material + "'");
    auto baseline = busy_bed(c.rolling, BedOrder::built, KernelIsa::baseline, c.critical_speed_m_s, c.moving_material);
    const std::int64_t steps = c.moving_material.empty() ? 8000 : 20000;  // the bed has landed: most grains touch
    baseline->step(steps);
    EXPECT_EQ(baseline->kernel_isa(), "baseline");
    EXPECT_GT(baseline->neighbour_stats().pair_contacts, 100u);
    // the lanes' scan with its branch (this bed's ~2000 listed pairs) and without (forced)
    for (const auto& [isa, branch_free_min_pairs] :
         {std::pair<std::string, std::size_t>{"avx2", 16384}, {"avx2", 0}, {"avx512", 16384}, {"avx512", 0}}) {
      SCOPED_TRACE("branch-free scan above " + std::to_string(branch_free_min_pairs) + " pairs");
      auto lanes = busy_bed(c.rolling, BedOrder::built, isa == "avx2" ? KernelIsa::avx2 : KernelIsa::avx512,
                            c.critical_speed_m_s, c.moving_material, branch_free_min_pairs);
      lanes->step(steps);
      const std::string expected = c.on_lanes ? isa + "-lanes" : "avx2-rows";
      if (lanes->kernel_isa() != expected) {
        ASSERT_TRUE(c.on_lanes) << lanes->kernel_isa();  // a mixed scene always runs the scalar rows
        std::cout << "this CPU has no " << isa << " (it runs " << lanes->kernel_isa() << "): not compared\n";
        continue;
      }
      const Particles& a = baseline->particles();
      const Particles& b = lanes->particles();
      EXPECT_TRUE(bit_identical(a.position_m, b.position_m)) << expected;
      EXPECT_TRUE(bit_identical(a.velocity_m_s, b.velocity_m_s)) << expected;
      EXPECT_TRUE(bit_identical(a.spin_rad_s, b.spin_rad_s)) << expected;
      EXPECT_EQ(baseline->energies().dissipated_J, lanes->energies().dissipated_J) << expected;
    }
  }
}

// The pair pass, the wall contacts and the kicks after them run in one parallel region
// (simulation.cpp, forces_then_kicks); it must give the bits of the separate passes, with the
// limiter, on 1 and 2 threads, on the bed without its floor plane and with it (whose contacts each
// grain adds after its pairs). In the bed as built thread 1 holds the upper layers, so no grain it
// waits for touches the floor; shuffled, many do (their walls come after the hand-off's wait).
TEST(Determinism, MergedRegionEqualsSeparatePasses) {
  const std::vector<std::pair<BedOrder, bool>> beds{
      {BedOrder::built, false}, {BedOrder::built, true}, {BedOrder::shuffled, true}};
  for (const auto& [order, floor_plane] : beds) {
    for (const int threads : {1, 2}) {
      ThreadCount scope(threads);
      std::vector<std::unique_ptr<Simulation>> runs;
      for (const bool merged : {true, false}) {
        runs.push_back(busy_bed(RollingModel::constant_torque, order, KernelIsa::best_available, 1e-4, "",
                                SimulationConfig{}.branch_free_scan_min_pairs, floor_plane, merged));
        runs.back()->step(8000);  // the bed has landed: most grains touch
      }
      const std::string what = std::to_string(threads) + " threads, floor plane " + (floor_plane ? "on" : "off") +
                               (order == BedOrder::shuffled ? ", shuffled" : "");
      if (floor_plane) {
        EXPECT_GT(runs[0]->neighbour_stats().wall_contacts, 0u);
      } else {
        EXPECT_EQ(runs[0]->neighbour_stats().wall_contacts, 0u);
      }
      EXPECT_EQ(runs[0]->neighbour_stats().wall_contacts, runs[1]->neighbour_stats().wall_contacts) << what;
      EXPECT_GT(runs[0]->neighbour_stats().pair_contacts, 100u);
      const Particles& a = runs[0]->particles();
      const Particles& b = runs[1]->particles();
      EXPECT_TRUE(bit_identical(a.position_m, b.position_m)) << what;
      EXPECT_TRUE(bit_identical(a.velocity_m_s, b.velocity_m_s)) << what;
      EXPECT_TRUE(bit_identical(a.spin_rad_s, b.spin_rad_s)) << what;
      EXPECT_EQ(runs[0]->energies().dissipated_J, runs[1]->energies().dissipated_J) << what;
    }
  }
}

/// A per-grain force that changes every step (as the local stage's forcing does): a horizontal
/// push m a sin(0.01 step), so a step evaluated at the wrong step number changes the bits.
class SwayingPush final : public ForceTerm {
 public:
  [[nodiscard]] std::string name() const override { return "swaying_push"; }
  void add_forces(const ForceContext& context, std::span<Vec3> force_N) const override {
    const double a_m_s2 = 0.05 * std::sin(0.01 * static_cast<double>(context.step));
    for (const int i : context.moving) force_N[static_cast<std::size_t>(i)].x() += context.mass_kg[i] * a_m_s2;
  }
  [[nodiscard]] bool per_grain() const override { return true; }
};

// Within one step(n) call the second half-kick of a step and the first of the next run as one
// pass, and the steps between two guard steps share one parallel region (merged_steps); step by
// step they run apart. Both must give the same bits, with and without the critical-speed limiter
// (applied between the two), across guard steps and list rebuilds, with a force that changes every
// step.
TEST(Determinism, StepsInOneCallEqualStepsOneByOne) {
  constexpr std::int64_t steps = 3000;
  const auto state_after = [](std::optional<double> critical_speed, bool one_by_one) {
    auto sim = busy_bed(RollingModel::constant_torque, BedOrder::built, KernelIsa::best_available, critical_speed);
    sim->add_force_term(std::make_unique<SwayingPush>());
    if (one_by_one) {
      for (std::int64_t k = 0; k < steps; ++k) sim->step(1);
    } else {
      sim->step(steps);
    }
    EXPECT_GT(sim->neighbour_stats().rebuilds, 1);
    const Particles& p = sim->particles();
    return std::tuple{p.position_m, p.velocity_m_s, p.spin_rad_s, sim->energies().dissipated_J,
                      sim->energies().external_work_J};
  };
  std::vector<std::vector<Vec3>> positions_in_one_call;
  for (std::optional<double> critical_speed : {std::optional<double>{}, std::optional<double>{2e-3}}) {
    const auto [x_call, v_call, w_call, dissipated_call, work_call] = state_after(critical_speed, false);
    const auto [x_each, v_each, w_each, dissipated_each, work_each] = state_after(critical_speed, true);
    EXPECT_TRUE(bit_identical(x_call, x_each));
    EXPECT_TRUE(bit_identical(v_call, v_each));
    EXPECT_TRUE(bit_identical(w_call, w_each));
    EXPECT_EQ(dissipated_call, dissipated_each);
    EXPECT_EQ(work_call, work_each);
    positions_in_one_call.push_back(x_call);
  }
  // the limiter acts in this bed: with it the grains end elsewhere
  EXPECT_FALSE(bit_identical(positions_in_one_call[0], positions_in_one_call[1]));
}

// The engine's preferred order (moving spheres first, each group along a Morton curve) is a
// permutation of the scene: the bed follows the same trajectory, grain by grain (by id), to
// rounding (the sums over a grain's contacts are taken in another order).
TEST(Determinism, TheSceneInEngineOrderFollowsTheSameTrajectory) {
  auto file_order = busy_bed();
  auto engine = busy_bed(RollingModel::constant_torque, BedOrder::engine);
  const Particles& a = file_order->particles();
  const Particles& b = engine->particles();
  ASSERT_EQ(a.size(), b.size());
  const auto first_fixed = std::find(b.fixed.begin(), b.fixed.end(), 1);
  EXPECT_TRUE(std::all_of(first_fixed, b.fixed.end(), [](std::uint8_t f) { return f == 1; }));
  EXPECT_NE(a.id, b.id);
  file_order->step(6000);
  engine->step(6000);
  std::vector<std::size_t> index_in_a(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) index_in_a[static_cast<std::size_t>(a.id[i])] = i;
  double largest_m = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    const std::size_t i = index_in_a[static_cast<std::size_t>(b.id[k])];
    EXPECT_EQ(a.fixed[i], b.fixed[k]);
    largest_m = std::max(largest_m, (a.position_m[i] - b.position_m[k]).norm());
  }
  EXPECT_LT(largest_m, 1e-9) << "after " << engine->neighbour_stats().pair_contacts << " contacts";
  EXPECT_GT(engine->neighbour_stats().pair_contacts, 100u);
}

// Export after 8000 steps, restore into a freshly built scene, continue: bit-identical to the
// uninterrupted run, tangential springs included (and on another thread count).
TEST(Determinism, RestartWithContactHistoryIsExact) {
  auto reference = busy_bed();
  reference->step(8000);
  const RestartState state = reference->export_state();
  EXPECT_GT(state.pair_id_p.size(), 50u);
  EXPECT_GT(state.wall_index.size(), 0u);
  reference->step(1000);

  ThreadCount scope(1);
  auto restarted = busy_bed();
  restarted->import_state(state);
  EXPECT_EQ(restarted->step_count(), 8000);
  restarted->step(1000);
  EXPECT_TRUE(bit_identical(reference->particles().position_m, restarted->particles().position_m));
  EXPECT_TRUE(bit_identical(reference->particles().spin_rad_s, restarted->particles().spin_rad_s));
  EXPECT_EQ(reference->energies().balance(), restarted->energies().balance());

  // without the history the continuation differs: the test can see a lost history
  RestartState amnesic = state;
  amnesic.pair_id_p.clear();
  amnesic.pair_id_q.clear();
  amnesic.pair_tangential_spring_m.resize(0, 3);
  auto forgetful = busy_bed();
  forgetful->import_state(amnesic);
  forgetful->step(1000);
  EXPECT_FALSE(bit_identical(reference->particles().position_m, forgetful->particles().position_m));
}

TEST(Determinism, RestartWithRollingSpringHistoryIsExact) {
  ThreadCount scope(1);
  auto reference = busy_bed(RollingModel::spring_dashpot_slider);
  reference->step(8000);
  const RestartState state = reference->export_state();
  EXPECT_GT(state.pair_rolling_spring_rad.rows(), 50);
  reference->step(500);
  auto restarted = busy_bed(RollingModel::spring_dashpot_slider);
  restarted->import_state(state);
  restarted->step(500);
  EXPECT_TRUE(bit_identical(reference->particles().position_m, restarted->particles().position_m));
  EXPECT_TRUE(bit_identical(reference->particles().spin_rad_s, restarted->particles().spin_rad_s));
}

TEST(Determinism, ImportRejectsAnotherScene) {
  auto sim = busy_bed();
  RestartState state = sim->export_state();
  state.id.pop_back();
  EXPECT_THROW(sim->import_state(state), InputError);
}

namespace {
/// A sphere resting on a fixed sphere 20° off the top, held there by friction (μ_s = 1 > tan 20°).
/// `free_first` lists the free sphere (id 1) before the fixed one (id 0).
std::unique_ptr<Simulation> perched_sphere(const Vec3& position, const Vec3& fixed_position, bool free_first = false) {
  Particles p;
  if (free_first) p.add_with_density(1, position, radius_m, density_kg_m3, 0, false);
  p.add_with_density(0, fixed_position, radius_m, density_kg_m3, 0, true);
  if (!free_first) p.add_with_density(1, position, radius_m, density_kg_m3, 0, false);
  const Material m = custom_material(1.0, 2.0, 0, 0.3, 0.3, 1e3, 2.0 / 7.0 * 1e3);  // rolling held too
  SimulationConfig config = open_config(contact_duration_s(m.k_n_kg_s2, sphere_mass_kg(), m.eps_n) / 50);
  config.rolling_model = RollingModel::constant_torque_held;
  auto sim = std::make_unique<Simulation>(std::move(p), std::vector<Material>{m}, config);
  sim->add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -9.81)));
  return sim;
}
}  // namespace

// A settled contact restarted with its springs (e.g. a pile from its build) stays put; restarted
// with unloaded springs it first slips until they take the load again (the cold start).
TEST(Determinism, SeededPairHistoryStartsASettledContactLoaded) {
  const double tilt = 20.0 * pi / 180.0;
  auto settle = perched_sphere(2 * radius_m * Vec3(std::sin(tilt), 0, std::cos(tilt)), Vec3::Zero());
  settle->step(20000);
  const RestartState settled = settle->export_state();
  ASSERT_EQ(settled.pair_id_p.size(), 1u);
  const Vec3 at = settle->particles().position_m[1];
  const auto moved_after_restart = [&](bool seeded, bool free_first) {
    auto sim = perched_sphere(at, Vec3::Zero(), free_first);
    if (seeded) sim->seed_pair_history(settled);
    sim->step(2000);
    return (sim->particles().position_m[free_first ? 0 : 1] - at).norm();
  };
  const double seeded = moved_after_restart(true, false), cold = moved_after_restart(false, false);
  EXPECT_LT(seeded, 1e-3 * cold) << seeded << " m vs " << cold << " m";
  EXPECT_GT(cold, 1e-6);
  // the same contact in a scene that lists its spheres the other way round: the pair now lives in
  // the free sphere's row and its springs are seen from that sphere (both histories change sign)
  const double seeded_reversed = moved_after_restart(true, true);
  EXPECT_LT(seeded_reversed, 1e-3 * cold) << seeded_reversed << " m vs " << cold << " m";
  RestartState far = settled;
  far.pair_id_q[0] = 7;  // no such grain
  auto sim = perched_sphere(at, Vec3::Zero());
  EXPECT_THROW(sim->seed_pair_history(far), InputError);
}
