// tidepile-forcing end to end on a real body model and flyby.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/frames/forcing_artifact.hpp"
#include "tidepile/frames/interpolation.hpp"
#include "tidepile/frames/local_frame_force.hpp"

namespace fs = std::filesystem;
using tidepile::testing::bin;
using tidepile::testing::run_process;

namespace {

class ForcingStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tidepile-forcing-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const std::string d = dir_.string();
    ASSERT_EQ(run_process(bin("tidepile-rubblepile") + " --quiet --out " + d + "/body.h5").exit_code, 0);
    ASSERT_EQ(run_process(bin("tidepile-flyby") + " --quiet --set trajectory=5 --in body=" + d + "/body.h5 --out " + d +
                          "/flyby.h5")
                  .exit_code,
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static tidepile::testing::ProcessResult forcing(const std::string& args, const std::string& out) {
    const std::string d = dir_.string();
    return run_process(bin("tidepile-forcing") + " --quiet --in body=" + d + "/body.h5 --in flyby=" + d +
                       "/flyby.h5 --out " + d + "/" + out + " --set map_longitudes=12 --set map_latitudes=6 " + args);
  }
  static inline fs::path dir_;
};

}  // namespace

TEST_F(ForcingStage, WritesEveryTermAndTheirSumForEachSite) {
  const auto r = forcing("--set sites=p_y,lat:20:lon:-30", "f.h5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const tidepile::artifact::Reader f(dir_ / "f.h5", tidepile::frames::forcing_layout());
  const auto n = f.vector("/time").size();
  for (const char* site : {"/sites/p_y/", "/sites/lat_20_lon_m30/"}) {
    const auto total = f.matrix(std::string(site) + "effective_gravity");
    ASSERT_EQ(total.rows(), n) << site;
    auto parts = (f.matrix(std::string(site) + "tidal") + f.matrix(std::string(site) + "centrifugal") +
                  f.matrix(std::string(site) + "ltif"))
                     .eval();
    const Eigen::RowVector3d fa = f.vector(std::string(site) + "self_gravity").transpose();
    parts.rowwise() += fa;
    EXPECT_LT((parts - total).cwiseAbs().maxCoeff(), 1e-19) << site;
    EXPECT_EQ(f.vector(std::string(site) + "delta_slope")(0), 0.0);
  }
  // The recorded model difference is the one the two recorded F_A give.
  const double diff =
      (f.vector("/sites/p_y/self_gravity_spheres") - f.vector("/sites/p_y/self_gravity_ellipsoid")).norm() /
      f.vector("/sites/p_y/self_gravity_ellipsoid").norm();
  double recorded = -1;
  for (const auto& e : f.provenance().error_estimates)
    if (e.name == "self_gravity_model_difference") recorded = e.value;
  EXPECT_GE(recorded, diff);
  EXPECT_LT(recorded, 0.1);
  EXPECT_LT(f.scalar("/summary/max_abs_delta_slope"), 2.0 * 3.14159265 / 180.0);  // paper: below 2°
}

// What the local stage reads back reproduces F_E at the site (uniform form) at every record time.
TEST_F(ForcingStage, SiteRecordRoundTripsToTheUniformForm) {
  ASSERT_EQ(forcing("--set sites=p_y", "r.h5").exit_code, 0);
  const auto rec = tidepile::frames::read_site_record(dir_ / "r.h5", "p_y");
  const tidepile::frames::SiteInterpolant interp(rec);
  tidepile::frames::LocalTerms uniform;
  uniform.full_form = false;
  for (Eigen::Index k = 0; k < rec.time_s.size(); k += 97) {
    const auto a = tidepile::frames::local_acceleration(rec, interp.at(rec.time_s(k)), uniform, {}, {});
    // Tidal = F_P − d²R_C/dt² cancels two terms of |d²R_C/dt²| ~ 0.3 m/s²: rounding at that scale.
    EXPECT_LT((a - rec.effective_gravity.row(k).transpose()).norm(), 1e-15 * rec.com_acceleration.row(k).norm()) << k;
  }
  EXPECT_THROW(tidepile::frames::read_site_record(dir_ / "r.h5", "p_q"), tidepile::InputError);
}

// The interpolation error estimate (odd samples from even ones) against the true error: a record
// at 100 s cadence interpolated onto a 10 s record of the same flyby.
TEST_F(ForcingStage, InterpolationErrorEstimateMatchesADenseReference) {
  const std::string d = dir_.string();
  for (const char* cadence : {"10", "100"})
    ASSERT_EQ(
        run_process(bin("tidepile-flyby") + " --quiet --set trajectory=5 --set cadence=" + cadence + " --in body=" + d +
                    "/body.h5 --out " + d + "/flyby-" + cadence + ".h5 && " + bin("tidepile-forcing") +
                    " --quiet --set sites=p_x --set map_longitudes=4 --set map_latitudes=2 --in body=" + d +
                    "/body.h5 --in flyby=" + d + "/flyby-" + cadence + ".h5 --out " + d + "/forcing-" + cadence + ".h5")
            .exit_code,
        0);
  const tidepile::artifact::Reader dense(dir_ / "forcing-10.h5", tidepile::frames::forcing_layout());
  const tidepile::artifact::Reader coarse(dir_ / "forcing-100.h5", tidepile::frames::forcing_layout());
  const tidepile::frames::CubicSeries interpolated(coarse.vector("/time"),
                                                   coarse.matrix("/sites/p_x/effective_gravity"));
  const auto t = dense.vector("/time");
  const auto reference = dense.matrix("/sites/p_x/effective_gravity");
  double actual = 0;
  for (Eigen::Index k = 0; k < t.size(); ++k)
    actual = std::max(actual, (interpolated.at(t(k)) - reference.row(k).transpose()).norm());
  double estimate = 0;
  for (const auto& e : coarse.provenance().error_estimates)
    if (e.name == "interpolation_error_effective_gravity") estimate = e.value;
  EXPECT_GT(estimate, actual / 3) << actual;  // the estimate is honest to a small factor
  EXPECT_LT(estimate, actual * 3) << actual;
}

TEST_F(ForcingStage, SameResultForAnyThreadCount) {
  ASSERT_EQ(forcing("--threads 1", "t1.h5").exit_code, 0);
  ASSERT_EQ(forcing("--threads 2", "t2.h5").exit_code, 0);
  EXPECT_EQ(tidepile::artifact::content_hash(dir_ / "t1.h5"), tidepile::artifact::content_hash(dir_ / "t2.h5"));
}

TEST_F(ForcingStage, BadSiteIsNamedAndExitsTwo) {
  const auto r = forcing("--set sites=p_y,equator", "bad.h5");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("'sites': found 'equator'"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad.h5"));
  const auto wrong_input =
      run_process(bin("tidepile-forcing") + " --quiet --in body=" + dir_.string() +
                  "/flyby.h5 --in flyby=" + dir_.string() + "/flyby.h5 --out " + dir_.string() + "/x.h5");
  EXPECT_EQ(wrong_input.exit_code, 2);
  EXPECT_NE(wrong_input.output.find("expected 'tidepile.body'"), std::string::npos) << wrong_input.output;
}

// The paper's sites are level (§3.2): a site that starts steeper than level_tolerance is warned
// of. The searched hcp lattice tilts p_x by 4.4° and p_z by 1.0°; the default body keeps all six
// poles level. (The flyby is the default body's: the start slope is F_A's.)
TEST_F(ForcingStage, ASiteStartingOnASlopeIsWarnedOfTheDefaultPolesAreLevel) {
  const std::string d = dir_.string();
  ASSERT_EQ(run_process(bin("tidepile-rubblepile") + " --quiet --set placement=searched --set lattice=hcp --out " + d +
                        "/tilted.h5")
                .exit_code,
            0);
  const auto tilted =
      run_process(bin("tidepile-forcing") + " --in body=" + d + "/tilted.h5 --in flyby=" + d + "/flyby.h5 --out " + d +
                  "/tilted_forcing.h5 --set map_longitudes=4 --set map_latitudes=2 --set sites=p_x,p_z "
                  "--set level_tolerance=2");
  ASSERT_EQ(tilted.exit_code, 0) << tilted.output;
  EXPECT_NE(tilted.output.find("site p_x starts on a slope of 4.4"), std::string::npos) << tilted.output;
  EXPECT_EQ(tilted.output.find("site p_z starts"), std::string::npos) << tilted.output;  // 1.0° < 2°
  const auto level = forcing("--set sites=p_x,p_y,p_z", "level.h5");
  ASSERT_EQ(level.exit_code, 0) << level.output;
  EXPECT_EQ(level.output.find("starts on a slope"), std::string::npos) << level.output;
  const tidepile::artifact::Reader f(dir_ / "level.h5", tidepile::frames::forcing_layout());
  EXPECT_LT(f.vector("/start_slope/poles").maxCoeff() * 180 / M_PI, 0.2);
}

// The homogeneous ellipsoid as a body model: no spheres, so its own field and the gravity-gradient
// torque are used by default, and asking for the spheres is a clear error.
TEST_F(ForcingStage, TheEllipsoidBodyModelRunsOnItsOwnFieldAndRefusesTheSpheres) {
  const std::string d = dir_.string();
  ASSERT_EQ(run_process(bin("tidepile-rubblepile") + " --quiet --set model=ellipsoid --out " + d + "/ell.h5").exit_code,
            0);
  const std::string flyby = bin("tidepile-flyby") + " --quiet --set trajectory=5 --in body=" + d + "/ell.h5 --out " + d;
  tidepile::testing::expect_refused(flyby + "/ell_flyby_bad.h5 --set torque=spheres", "homogeneous ellipsoid");
  ASSERT_EQ(run_process(flyby + "/ell_flyby.h5").exit_code, 0);
  const std::string forcing = bin("tidepile-forcing") + " --quiet --in body=" + d + "/ell.h5 --in flyby=" + d +
                              "/ell_flyby.h5 --set map_longitudes=4 --set map_latitudes=2 --out " + d;
  tidepile::testing::expect_refused(forcing + "/ell_bad.h5 --set self_gravity=spheres",
                                    "'self_gravity': found spheres, expected body or ellipsoid");
  const auto ok = run_process(forcing + "/ell_forcing.h5");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const tidepile::artifact::Reader f(dir_ / "ell_forcing.h5", tidepile::frames::forcing_layout());
  EXPECT_EQ(f.string("/self_gravity_model"), "ellipsoid");
  EXPECT_EQ(f.vector("/sites/p_y/self_gravity"), f.vector("/sites/p_y/self_gravity_ellipsoid"));
  EXPECT_LT(f.vector("/start_slope/poles").maxCoeff() * 180 / M_PI, 0.2);
}
