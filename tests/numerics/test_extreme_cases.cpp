// Extreme encounters (issue 11): each runs to the end with finite values, or stops with a clear
// error that names the parameters; none writes non-finite values.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/constants.hpp"

namespace fs = std::filesystem;
using namespace tidepile;
using tidepile::testing::bin;
using tidepile::testing::run_process;

namespace {

class ExtremeCases : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tidepile-extreme-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    ASSERT_EQ(sh(bin("tidepile-rubblepile") + " --quiet --out body.h5").exit_code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static tidepile::testing::ProcessResult sh(const std::string& command) {
    return run_process("cd " + dir_.string() + " && " + command);
  }
  /// flyby + forcing with the given flyby settings; the largest |Δθ| over the surface (rad).
  static double max_slope_change(const std::string& body, const std::string& flyby_sets, const std::string& tag) {
    const auto flyby =
        sh(bin("tidepile-flyby") + " --quiet " + flyby_sets + " --in body=" + body + " --out flyby-" + tag + ".h5");
    EXPECT_EQ(flyby.exit_code, 0) << flyby.output;
    const auto forcing =
        sh(bin("tidepile-forcing") + " --quiet --set map_longitudes=12 --set map_latitudes=6 --in body=" + body +
           " --in flyby=flyby-" + tag + ".h5 --out forcing-" + tag + ".h5");
    EXPECT_EQ(forcing.exit_code, 0) << forcing.output;
    if (forcing.exit_code != 0) return NAN;
    const artifact::Reader f(dir_ / ("forcing-" + tag + ".h5"));
    for (const char* pole : {"p_x", "p_y", "p_z"})
      EXPECT_TRUE(f.vector(std::string("/poles/") + pole + "/delta_slope").allFinite()) << tag << " " << pole;
    EXPECT_TRUE(f.matrix("/map/max_abs_delta_slope").allFinite()) << tag;
    return f.scalar("/summary/max_abs_delta_slope");
  }
  static inline fs::path dir_;
};

}  // namespace

// Perigee at 1.5 R_E, inside the fluid Roche limit of 3.22 R_E (SPEC §5), on a hyperbola (11 km/s
// at perigee, above the 9.1 km/s escape speed there): finite forcing, and somewhere on the surface
// the effective gravity turns away from the ground (slope change beyond 90°: loose material
// lifts off), while at 5.6 R_E it stays below the paper's 2° (SPEC §5).
TEST_F(ExtremeCases, PerigeeInsideTheRocheLimitRunsWithFiniteForcing) {
  const double near =
      max_slope_change("body.h5", "--set trajectory=1 --set perigee_distance=1.5 --set perigee_speed=11000", "1p5");
  const double nominal = max_slope_change("body.h5", "--set trajectory=1", "5p6");
  EXPECT_LT(nominal, 2.0 * pi / 180.0);
  EXPECT_GT(near, 0.5 * pi) << near << " vs " << nominal;
  EXPECT_LE(near, pi);
}

// At 8.4 km/s a 1.5 R_E perigee is a bound orbit whose apogee (8.2 R_E) lies inside the default
// start distance of 18 R_E: a clear error naming the parameters, not a silent record.
TEST_F(ExtremeCases, ABoundOrbitThatNeverReachesTheStartDistanceIsRefused) {
  const auto r = sh(bin("tidepile-flyby") + " --set perigee_distance=1.5 --in body=body.h5 --out bound.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("start_distance"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("apogee"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "bound.h5"));
}

// Bulk density 0.1 g/cm³ (the paper's lowest, Roche limit 9.29 R_E) and a spin period of 2.2 h,
// just slower than the breakup period sqrt(3π/(Gρ)) = 2.13 h of a 2.4 g/cm³ sphere: both run to
// the end with finite forcing.
TEST_F(ExtremeCases, VeryLowDensityAndNearBreakupSpinRunToTheEnd) {
  ASSERT_EQ(sh(bin("tidepile-rubblepile") + " --quiet --set mass_source=density --set bulk_density=100 --out light.h5")
                .exit_code,
            0);
  EXPECT_TRUE(std::isfinite(max_slope_change("light.h5", "--set trajectory=1", "light")));
  EXPECT_TRUE(std::isfinite(max_slope_change("body.h5", "--set trajectory=1 --set spin_period=2.2", "fast")));
}
