// tidepile-avalanche end to end (issue 7): a synthetic local.h5 with known events and known
// displaced grains; the artifact and its CSV row must find exactly those. Bad input exits 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run_process.hpp"
#include "synthetic.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/avalanche/layout.hpp"
#include "tidepile/local/local_artifact.hpp"

namespace fs = std::filesystem;
using namespace tidepile;
using tidepile::testing::bin;
using tidepile::testing::bump;
using tidepile::testing::noisy_baseline;
using tidepile::testing::Pyramid;
using tidepile::testing::run_process;

namespace {

constexpr double hold_s = 100.0, perigee_s = 2000.0;  // simulation time of perigee
constexpr double dt_s = 1.0;  // the hold-end snapshot lies at the nearest step, here 0.4 s early
const Pyramid pile;
const double r = pile.radius_m;
// The truth: event 0 (1e-9 J at 1000 s) moves the apex grain 0.5 r and a buried grain 0.3 r;
// event 1 (3e-10 J at 3000 s) moves a grain of layer 2's outer ring 0.8 r; one grain moves
// 0.05 r (not displaced); during the hold one grain moves 2 r and the energy peaks (not counted).
const Eigen::Index apex = pile.at(4, 0, 0), buried = pile.at(1, 0, 0), ring = pile.at(2, 2, 2),
                   shaken = pile.at(3, 1, 1), settled = pile.at(1, 3, 0);

VecX times_s() { return VecX::LinSpaced(401, 0.0, 4000.0); }

VecX kinetic_J(double second_peak_J) {
  const VecX t = times_s();
  return noisy_baseline(t.size(), 1e-12, 0.3, 5) + bump(t, 50, 1e-9, 10) + bump(t, 1000, 1e-9, 30) +
         bump(t, 3000, second_peak_J, 20);
}

/// Snapshots at 0, the hold's end, 500, 1500, 2500, 3500 and 4000 s with the known moves.
std::vector<std::pair<double, MatN3>> snapshots() {
  std::vector<std::pair<double, MatN3>> s;
  MatN3 x = pile.position_m;
  x(settled, 0) += 2 * r;  // before the hold's end: not part of the window
  s.emplace_back(0.0, x);
  x(settled, 0) -= 2 * r;
  s.emplace_back(hold_s - 0.4 * dt_s, x);
  s.emplace_back(500.0, x);
  x(apex, 0) += 0.5 * r, x(buried, 2) += 0.3 * r, x(shaken, 1) += 0.05 * r;
  s.emplace_back(1500.0, x);
  s.emplace_back(2500.0, x);
  x(ring, 0) += 0.8 * r;
  s.emplace_back(3500.0, x);
  s.emplace_back(4000.0, x);
  return s;
}

/// A local.h5 in the local layout; `skip`: a dataset left out (the layout is told it is absent).
/// `spin_J`: a constant rotational energy added (grains spinning freely, as on the plane with mu_t = 0);
/// `sample_shift_s`: the energy samples taken that much later (another schedule); `still`: a grain
/// that does not move in this run (its moves left out of every snapshot); `hold_max_J`: the hold's
/// largest kinetic energy, after a quiet start when `quiet_start`.
void write_local(const fs::path& path, const VecX& kinetic, const std::string& mode, const std::string& skip = "",
                 double spin_J = 0.0, double sample_shift_s = 0.0, Eigen::Index still = -1, double hold_max_J = 0.0,
                 bool quiet_start = false,
                 const artifact::Provenance& provenance = {"test_avalanche_stage", "", "", {}, 0.0, 1, {}}) {
  artifact::Layout layout = local::local_layout();
  std::erase_if(layout.datasets, [&](const artifact::DatasetSpec& d) { return d.path == skip; });
  artifact::Writer w(path, layout);
  const auto put = [&](const std::string& where, const auto& data) {
    if (where != skip) w.write(where, data);
  };
  const VecX t = (times_s().array() + sample_shift_s).matrix();
  const auto n = pile.position_m.rows();
  put("/series/time", t);
  put("/series/forcing_time", (t.array() - perigee_s).matrix());
  put("/series/kinetic_translational", (0.75 * kinetic).eval());
  put("/series/kinetic_rotational", (0.25 * kinetic.array() + spin_J).matrix().eval());
  put("/series/max_speed", VecX::Zero(t.size()));
  put("/series/planet_distance", (3.5e7 + 1e3 * (t.array() - perigee_s).abs()).matrix());
  put("/series/energy_balance", VecX::Zero(t.size()));
  auto snaps = snapshots();
  if (still >= 0)
    for (auto& [time_s, x] : snaps) x.row(still) = pile.position_m.row(still);
  Eigen::MatrixXd times(static_cast<Eigen::Index>(snaps.size()), 2);
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    put("/snapshots/00000" + std::to_string(k) + "/position", snaps[k].second);
    times.row(static_cast<Eigen::Index>(k)) << snaps[k].first, snaps[k].first - perigee_s;
  }
  put("/snapshot_times", times);
  put("/grains/radius", pile.grains.radius_m);
  put("/grains/mass", pile.grains.mass_kg);
  put("/grains/fixed", pile.grains.fixed);
  put("/grains/id", pile.grains.id);
  put("/final/position", snaps.back().second);
  put("/final/velocity", MatN3::Zero(n, 3));
  put("/final/spin", MatN3::Zero(n, 3));
  for (const char* name : {"/window/start_time", "/window/end_time", "/window/quiet_start_kinetic_energy"})
    w.write_scalar(name, 0.0);
  w.write_scalar("/window/quiet_start_time", quiet_start ? 400.0 : 0.0);
  w.write_scalar("/window/dt", dt_s);
  w.write_scalar("/window/hold", hold_s);
  w.write_string("/window/mode", mode);
  w.write_string("/terms", "synthetic");
  for (const auto& spec : layout.datasets)
    if (spec.path.rfind("/summary/", 0) == 0)
      w.write_scalar(spec.path, spec.path == "/summary/hold_max_kinetic_energy" ? hold_max_J : 0.0);
  w.commit(provenance);
}

class AvalancheStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tidepile-avalanche-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    write_local(dir_ / "local.h5", kinetic_J(3e-10), "flyby");
    // The reference moved at 3000 s, when the local run has its 3e-10 J peak, and at 2000 s.
    write_local(
        dir_ / "reference.h5",
        noisy_baseline(401, 1e-12, 0.3, 9) + bump(times_s(), 3000, 4e-10, 20) + bump(times_s(), 2000, 4e-10, 20),
        "no_flyby");
    write_local(dir_ / "not-a-reference.h5", kinetic_J(3e-10), "flyby");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static tidepile::testing::ProcessResult avalanche(const std::string& args) {
    return run_process("cd " + dir_.string() + " && " + bin("tidepile-avalanche") + " --quiet " + args);
  }
  /// The CSV sidecar as column name -> value.
  static std::map<std::string, double> csv_row(const fs::path& path) {
    std::ifstream in(path);
    std::string header, row, extra;
    std::getline(in, header);
    std::getline(in, row);
    EXPECT_FALSE(std::getline(in, extra)) << "one row only";
    std::map<std::string, double> out;
    std::stringstream h(header), v(row);
    for (std::string name, value; std::getline(h, name, ',') && std::getline(v, value, ',');)
      out[name.substr(0, name.find(" ["))] = std::stod(value);
    return out;
  }
  static inline fs::path dir_;
};

}  // namespace

TEST_F(AvalancheStage, FindsTheKnownEventsAndDisplacedGrains) {
  const auto result = avalanche("--in local=local.h5 --set avalanche_slope_change=0 --out avalanche.h5");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const artifact::Reader a(dir_ / "avalanche.h5", avalanche::avalanche_layout());
  EXPECT_EQ(a.string("/detection/baseline_source"), "robust");
  const VecX peak_t = a.vector("/events/peak_time");
  ASSERT_EQ(peak_t.size(), 2);
  EXPECT_DOUBLE_EQ(peak_t(0), 1000.0);
  EXPECT_DOUBLE_EQ(peak_t(1), 3000.0);
  EXPECT_DOUBLE_EQ(a.vector("/events/peak_forcing_time")(0), 1000.0 - perigee_s);
  EXPECT_DOUBLE_EQ(a.vector("/events/planet_distance")(0), 3.5e7 + 1e6);
  EXPECT_NEAR(a.vector("/events/peak_kinetic_energy")(0), 1e-9, 1.3e-12);
  EXPECT_NEAR(a.vector("/events/peak_kinetic_energy")(1), 3e-10, 1.3e-12);
  const auto before = a.vector<std::int64_t>("/events/snapshot_before"),
             after = a.vector<std::int64_t>("/events/snapshot_after");
  EXPECT_EQ(before(0), 2);  // 500 s
  EXPECT_EQ(after(0), 3);   // 1500 s
  EXPECT_EQ(before(1), 4);  // 2500 s
  EXPECT_EQ(after(1), 5);   // 3500 s
  EXPECT_EQ(a.vector<std::int64_t>("/events/displaced_grains"), (Eigen::Matrix<std::int64_t, 2, 1>(2, 1)));
  EXPECT_EQ(a.vector<std::int64_t>("/events/surface_grains"), (Eigen::Matrix<std::int64_t, 2, 1>(1, 1)));
  EXPECT_NEAR(a.vector("/events/max_displacement_over_radius")(0), 0.5, 1e-12);
  EXPECT_NEAR(a.vector("/events/max_displacement_over_radius")(1), 0.8, 1e-12);
  // Per grain: ids of sandpile.h5, in grain order within each event.
  const auto event_of = a.vector<std::int64_t>("/event_grains/event");
  const auto id = a.vector<std::int64_t>("/event_grains/grain_id");
  const auto surface = a.vector<std::uint8_t>("/event_grains/at_surface");
  ASSERT_EQ(id.size(), 3);
  const std::int64_t buried_id = pile.grains.id(buried), apex_id = pile.grains.id(apex), ring_id = pile.grains.id(ring);
  EXPECT_EQ(event_of, (Eigen::Matrix<std::int64_t, 3, 1>(0, 0, 1)));
  EXPECT_EQ(id, (Eigen::Matrix<std::int64_t, 3, 1>(buried_id, apex_id, ring_id)));
  EXPECT_EQ(surface, (Eigen::Matrix<std::uint8_t, 3, 1>(0, 1, 1)));
  EXPECT_DOUBLE_EQ(a.vector("/event_grains/depth_over_radius")(0), 6.0);
  // The whole window: the same three in grain order, not the grain that settled during the hold.
  EXPECT_EQ(a.vector<std::int64_t>("/encounter/grain_id"),
            (Eigen::Matrix<std::int64_t, 3, 1>(buried_id, ring_id, apex_id)));
  EXPECT_EQ(a.vector<std::int64_t>("/encounter/snapshots"), (Eigen::Matrix<std::int64_t, 2, 1>(1, 6)));
  EXPECT_DOUBLE_EQ(a.vector("/shape/height_before")(0), 8 * r);
  EXPECT_EQ(a.string("/classification"), "local_slides");  // 3 of 84 grains < 5 %

  const auto row = csv_row(dir_ / "avalanche.csv");
  EXPECT_EQ(row.size(), avalanche::summary_fields().size());
  EXPECT_EQ(row.at("event_count"), 2);
  EXPECT_EQ(row.at("displaced_grains"), 3);
  EXPECT_EQ(row.at("displaced_surface_grains"), 2);
  EXPECT_EQ(row.at("displaced_interior_grains"), 1);
  EXPECT_NEAR(row.at("max_displacement_over_radius"), 0.8, 1e-9);
  EXPECT_EQ(row.at("classification_code"), 1);
  EXPECT_NEAR(row.at("peak_kinetic_energy"), 1e-9, 1.3e-12);  // the hold's peak is not in the window
  EXPECT_NEAR(row.at("max_event_kinetic_energy"), 1e-9, 1.3e-12);
  EXPECT_DOUBLE_EQ(a.scalar("/summary/displaced_grains"), 3.0);
  EXPECT_FALSE(a.attribute_string("/", "input_hashes_yaml").empty());
  std::map<std::string, double> estimate;
  for (const auto& e : a.provenance().error_estimates) estimate[e.name] = e.value;
  EXPECT_NEAR(estimate.at("energy_sample_interval"), 10.0, 1e-9);
  EXPECT_NEAR(estimate.at("event_bracket_span"), 1000.0, 1e-9);  // 500-1500 s and 2500-3500 s
}

TEST_F(AvalancheStage, ClassificationThresholdIsAParameter) {
  const auto result =
      avalanche("--in local=local.h5 --set avalanche_slope_change=0 --set avalanche_fraction=0.03 --out frac.h5");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(artifact::Reader(dir_ / "frac.h5", avalanche::avalanche_layout()).string("/classification"), "avalanche");
  EXPECT_EQ(csv_row(dir_ / "frac.csv").at("classification_code"), 2);
}

TEST_F(AvalancheStage, TranslationalEnergyLeavesOutFreeSpins) {
  // A constant 1e-6 J of free spin hides both peaks in the total; the translational part keeps them.
  write_local(dir_ / "spinning.h5", kinetic_J(3e-10), "flyby", "", 1e-6);
  ASSERT_EQ(avalanche("--in local=spinning.h5 --out spin-total.h5").exit_code, 0);
  EXPECT_EQ(csv_row(dir_ / "spin-total.csv").at("event_count"), 0);
  const auto r = avalanche("--in local=spinning.h5 --set kinetic_energy=translational --out spin-translational.h5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const artifact::Reader a(dir_ / "spin-translational.h5", avalanche::avalanche_layout());
  ASSERT_EQ(a.vector("/events/peak_time").size(), 2);
  EXPECT_NEAR(a.vector("/events/peak_kinetic_energy")(0), 0.75e-9, 1.3e-12);  // the translational share
}

TEST_F(AvalancheStage, TheReferenceRunSuppressesPeaksWithinItsLevelAtTheirTime) {
  // At 3000 s the reference reached 4e-10 J: the local run's 3e-10 J peak there is within twice
  // that; its 1e-9 J peak at 1000 s, when the reference was quiet, is not.
  const auto result = avalanche("--in local=local.h5 --in reference=reference.h5 --out with-reference.h5");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const artifact::Reader a(dir_ / "with-reference.h5", avalanche::avalanche_layout());
  EXPECT_EQ(a.string("/detection/baseline_source"), "reference");
  ASSERT_EQ(a.vector("/events/peak_time").size(), 1);
  EXPECT_DOUBLE_EQ(a.vector("/events/peak_time")(0), 1000.0);
  // the level follows the reference within ±60 s (reference_window) and is the robust floor elsewhere
  const VecX t = a.vector("/detection/time"), level = a.vector("/detection/level");
  const auto at = [&](double time) { return level(static_cast<Eigen::Index>((time - t(0)) / 10.0 + 0.5)); };
  EXPECT_NEAR(at(3000.0), 4e-10, 2e-12);
  EXPECT_NEAR(at(3050.0), 4e-10, 2e-12);
  EXPECT_DOUBLE_EQ(at(1000.0), a.scalar("/summary/baseline_kinetic_energy"));
  EXPECT_LT(a.scalar("/summary/baseline_kinetic_energy"), 1e-11);
  // with no window the level is the reference's own energy at each time: its 4e-10 J peak still counts
  ASSERT_EQ(
      avalanche("--in local=local.h5 --in reference=reference.h5 --set reference_window=0 --out narrow.h5").exit_code,
      0);
  EXPECT_EQ(artifact::Reader(dir_ / "narrow.h5", avalanche::avalanche_layout()).vector("/events/peak_time").size(), 1);
}

// Issue 31: after a quiet start, the hold's largest kinetic energy is the pile's noise floor and the
// level is at least that: a 5e-10 J floor hides the 3e-10 J peak at 3000 s, not the 1e-9 J one at
// 1000 s. noise_floor_factor = 0 leaves it out, and a hold without a quiet start (the build's own
// settling) sets no floor.
TEST_F(AvalancheStage, AfterAQuietStartTheHoldsNoiseFloorRaisesTheLevel) {
  write_local(dir_ / "quiet.h5", kinetic_J(3e-10), "flyby", "", 0.0, 0.0, -1, 5e-10, true);
  write_local(dir_ / "unquiet.h5", kinetic_J(3e-10), "flyby", "", 0.0, 0.0, -1, 5e-10, false);
  const auto events = [&](const std::string& local, const std::string& settings, const std::string& out) {
    const auto result = avalanche("--in local=" + local + " " + settings + " --out " + out);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    const artifact::Reader a(dir_ / out, avalanche::avalanche_layout());
    return std::pair{a.vector("/events/peak_time"), a.string("/detection/baseline_source")};
  };
  const auto [floored, source] = events("quiet.h5", "", "quiet-floor.h5");
  ASSERT_EQ(floored.size(), 1);
  EXPECT_DOUBLE_EQ(floored(0), 1000.0);
  EXPECT_EQ(source, "robust+noise_floor");
  const VecX level =
      artifact::Reader(dir_ / "quiet-floor.h5", avalanche::avalanche_layout()).vector("/detection/level");
  EXPECT_GE(level.minCoeff(), 5e-10);
  EXPECT_EQ(events("quiet.h5", "--set noise_floor_factor=0", "quiet-nofloor.h5").first.size(), 2);
  const auto [unfloored, robust] = events("unquiet.h5", "", "unquiet.h5.out.h5");
  EXPECT_EQ(unfloored.size(), 2);
  EXPECT_EQ(robust, "robust");
}

// Issue 31: a pile the encounter leaves alone still rings as the tide changes, at the paper's
// "~10^-14 J" of its unaffected gravel pile (§3.3); the exact gravel run of seed 3 peaks five times at
// 2.7e-14 to 7.1e-14 J near perigee without moving a grain 0.1 r. The default floor (1e-13 J) leaves
// that ringing out and keeps the slip (2.4e-11 J) that run also has; with no floor each ring counts.
TEST_F(AvalancheStage, TheDefaultFloorLeavesALockedPilesTidalRingingOut) {
  const VecX t = times_s();
  VecX kinetic = noisy_baseline(t.size(), 1e-16, 0.3, 11) + bump(t, 3200, 2.4e-11, 20);
  for (const auto& [at_s, peak_J] :
       {std::pair{800.0, 2.7e-14}, std::pair{1100.0, 4.2e-14}, std::pair{1950.0, 7.1e-14}, std::pair{2800.0, 4.2e-14}})
    kinetic += bump(t, at_s, peak_J, 20);
  write_local(dir_ / "ringing.h5", kinetic, "flyby");
  const auto events = [&](const std::string& settings, const std::string& out) {
    const auto result = avalanche("--in local=ringing.h5 " + settings + " --out " + out);
    EXPECT_EQ(result.exit_code, 0) << result.output;
    return artifact::Reader(dir_ / out, avalanche::avalanche_layout()).vector("/events/peak_time");
  };
  const VecX by_default = events("", "ringing-default.h5");
  ASSERT_EQ(by_default.size(), 1);
  EXPECT_DOUBLE_EQ(by_default(0), 3200.0);
  EXPECT_EQ(events("--set energy_floor=0", "ringing-nofloor.h5").size(), 5);
}

// With a reference run the outcome rests on where the grains end with and without the planet: the
// moves both runs make (the pile's own relaxation after the hold, say) are not the planet's.
TEST_F(AvalancheStage, AgainstAReferenceOnlyTheMovesItDidNotMakeCount) {
  ASSERT_EQ(avalanche("--in local=local.h5 --out alone.h5").exit_code, 0);
  const auto alone = csv_row(dir_ / "alone.csv");
  EXPECT_TRUE(std::isnan(alone.at("displaced_grains_against_reference")));
  EXPECT_EQ(alone.at("classification_code"), 1);  // three grains displaced: local slides
  // reference.h5 makes the same moves as local.h5: none of them is the planet's
  ASSERT_EQ(avalanche("--in local=local.h5 --in reference=reference.h5 --out same-moves.h5").exit_code, 0);
  const auto same = csv_row(dir_ / "same-moves.csv");
  EXPECT_EQ(same.at("displaced_grains"), 3);
  EXPECT_EQ(same.at("displaced_grains_against_reference"), 0);
  EXPECT_EQ(same.at("slope_angle_change_against_reference_deg"), 0);  // the same end state
  EXPECT_EQ(same.at("classification_code"), 0);
  // a reference in which the ring grain stays put: its 0.8 r move alone is the planet's
  write_local(dir_ / "ring-still.h5", noisy_baseline(401, 1e-12, 0.3, 9), "no_flyby", "", 0.0, 0.0, ring);
  const auto r = avalanche("--in local=local.h5 --in reference=ring-still.h5 --out ring-moved.h5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto moved = csv_row(dir_ / "ring-moved.csv");
  EXPECT_EQ(moved.at("displaced_grains_against_reference"), 1);
  EXPECT_NEAR(moved.at("max_displacement_against_reference_over_radius"), 0.8, 1e-9);
  EXPECT_EQ(moved.at("classification_code"), 1);
}

TEST_F(AvalancheStage, AReferenceOnAnotherScheduleIsRefused) {
  write_local(dir_ / "other-schedule.h5", noisy_baseline(401, 1e-12, 0.3, 9), "no_flyby", "", 0.0, 20.0);
  const auto r = avalanche("--in local=local.h5 --in reference=other-schedule.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("the same schedule"), std::string::npos) << r.output;
}

TEST_F(AvalancheStage, BadInputExitsTwoNamingTheFile) {
  {
    std::ofstream(dir_ / "text.h5") << "not hdf5";
    const auto r = avalanche("--in local=text.h5");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("text.h5"), std::string::npos) << r.output;
  }
  {
    // A local.h5 without its rotational kinetic energy.
    write_local(dir_ / "short.h5", kinetic_J(3e-10), "flyby", "/series/kinetic_rotational");
    const auto r = avalanche("--in local=short.h5");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("short.h5"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("/series/kinetic_rotational"), std::string::npos) << r.output;
  }
  {
    VecX kinetic = kinetic_J(3e-10);
    kinetic(200) = std::nan("");
    write_local(dir_ / "nan.h5", kinetic, "flyby");
    const auto r = avalanche("--in local=nan.h5");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("nan.h5"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("/series/kinetic_translational"), std::string::npos) << r.output;
  }
  {
    // An artifact of another kind.
    const artifact::Layout other{"tidepile.other", 1, "", {{"/x", artifact::DType::f64, {}, "1", ""}}};
    artifact::Writer w(dir_ / "other.h5", other);  // the writer keeps a reference to its layout
    w.write_scalar("/x", 1.0);
    w.commit(artifact::Provenance{"test", "", "", {}, 0.0, 1, {}});
    const auto r = avalanche("--in local=other.h5");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("other.h5"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("tidepile.local"), std::string::npos) << r.output;
  }
  {
    const auto r = avalanche("--in local=local.h5 --in reference=not-a-reference.h5");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("not-a-reference.h5"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("no_flyby"), std::string::npos) << r.output;
  }
  {
    const auto r = avalanche("--in local=local.h5 --set displacement_threshold=-1");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("displacement_threshold"), std::string::npos) << r.output;
  }
}

TEST_F(AvalancheStage, HelpListsEveryParameterWithUnitAndDefault) {
  const auto r = run_process(bin("tidepile-avalanche") + " --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* text : {"displacement_threshold", "[grain_radius], default 0.1", "relative_prominence",
                           "avalanche_fraction", "--in", "reference"})
    EXPECT_NE(r.output.find(text), std::string::npos) << text;
}

// The slump's direction (paper §3.4: "slumping toward the receding planet"): the displaced grains'
// mass-weighted mean shift in the floor plane (here along +x: the apex 0.5 r and the ring grain 0.8 r,
// the buried grain only up), against the planet's azimuth at perigee from the forcing the run read.
TEST_F(AvalancheStage, TheSlumpDirectionIsGivenAgainstThePlanetsAtPerigee) {
  const std::string d = dir_.string();
  ASSERT_EQ(run_process(bin("tidepile-rubblepile") + " --quiet --out " + d + "/body.h5").exit_code, 0);
  ASSERT_EQ(
      run_process(bin("tidepile-flyby") + " --quiet --in body=" + d + "/body.h5 --out " + d + "/flyby.h5").exit_code,
      0);
  ASSERT_EQ(run_process(bin("tidepile-forcing") +
                        " --quiet --set sites=p_y --set map_longitudes=12 --set "
                        "map_latitudes=6 --in body=" +
                        d + "/body.h5 --in flyby=" + d + "/flyby.h5 --out " + d + "/forcing.h5")
                .exit_code,
            0);
  write_local(dir_ / "read-forcing.h5", kinetic_J(3e-10), "flyby", "", 0.0, 0.0, -1, 0.0, false,
              {"test_avalanche_stage",
               "",
               "site: p_y\n",
               {{"forcing", artifact::content_hash(dir_ / "forcing.h5")}},
               0.0,
               1,
               {}});
  const auto ran = avalanche("--in local=read-forcing.h5 --in forcing=forcing.h5 --out slump.h5");
  ASSERT_EQ(ran.exit_code, 0) << ran.output;
  const artifact::Reader a(dir_ / "slump.h5");
  const double m_apex = pile.grains.mass_kg(apex), m_ring = pile.grains.mass_kg(ring);
  EXPECT_DOUBLE_EQ(a.scalar("/summary/slump_azimuth_deg"), 0.0);
  EXPECT_NEAR(a.scalar("/summary/slump_shift"),
              (0.5 * r * m_apex + 0.8 * r * m_ring) / (m_apex + m_ring + pile.grains.mass_kg(buried)), 1e-15);
  // the planet's azimuth at the forcing sample nearest perigee: a second reading, within its motion over a sample
  const artifact::Reader f(dir_ / "forcing.h5");
  const VecX t = f.vector("/time_from_perigee");
  Eigen::Index nearest = 0;
  t.cwiseAbs().minCoeff(&nearest);
  const MatN3 planet = f.matrix("/sites/p_y/planet_position");
  const double planet_deg = std::atan2(planet(nearest, 1), planet(nearest, 0)) * 180 / M_PI;
  const auto apart_deg = [](double a_deg, double b_deg) { return std::abs(std::remainder(a_deg - b_deg, 360.0)); };
  EXPECT_LT(apart_deg(a.scalar("/summary/planet_azimuth_at_perigee_deg"), planet_deg), 0.5);
  const double from_planet = a.scalar("/summary/slump_from_planet_deg");
  EXPECT_GT(from_planet, -180.0);
  EXPECT_LE(from_planet, 180.0);
  EXPECT_LT(apart_deg(from_planet, -a.scalar("/summary/planet_azimuth_at_perigee_deg")), 1e-9);
  // without the forcing the planet's direction is unknown; a forcing the run did not read is refused
  ASSERT_EQ(avalanche("--in local=read-forcing.h5 --out no-forcing.h5").exit_code, 0);
  EXPECT_TRUE(std::isnan(artifact::Reader(dir_ / "no-forcing.h5").scalar("/summary/slump_from_planet_deg")));
  const auto other = avalanche("--in local=local.h5 --in forcing=forcing.h5 --out other.h5");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.output.find("records for its input 'forcing' (none)"), std::string::npos) << other.output;
}
