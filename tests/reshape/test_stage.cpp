// tidepile-reshape end to end on a small pile: rubblepile -> body.h5 -> reshape -> reshape.h5.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/reshape/reshape_artifact.hpp"

namespace {
using namespace tidepile;
using tidepile::testing::bin;
using tidepile::testing::run_process;

class ReshapeStage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("tidepile-reshape-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    const auto made = run_process(bin("tidepile-rubblepile") +
                                  " --quiet --set sphere_count=120 --set equivalent_radius=60 --set mass_source=density"
                                  " --out " +
                                  body().string());
    ASSERT_EQ(made.exit_code, 0) << made.output;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  [[nodiscard]] std::filesystem::path body() const { return dir_ / "body.h5"; }
  std::filesystem::path dir_;
};

TEST_F(ReshapeStage, SmallPileFliesPastAtAShortWindowAndReportsItsShapeChange) {
  const auto out = dir_ / "reshape.h5";
  // A short window (5.6 R_E perigee, 6.5 R_E either side) keeps the run to seconds.
  const auto run = run_process(
      bin("tidepile-reshape") +
      " --quiet --threads 2 --set settle_damped=2000 --set settle_min=1000 --set settle_max=8000 --set settle_hold=2000"
      " --set start_distance=6.5"
      " --set end_distance=6.5 --set bulk_density=2400 --in body=" +
      body().string() + " --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const artifact::Reader r(out, reshape::reshape_layout());
  EXPECT_EQ(r.scalar("/summary/holds_shape"), 1.0);
  EXPECT_EQ(r.scalar("/summary/steady"), 1.0);
  EXPECT_NEAR(r.scalar("/summary/bulk_density"), 2400.0, 1e-9);
  EXPECT_NEAR(r.scalar("/summary/roche_limit_planet_radii"), 3.22, 0.006);  // paper Table 2
  const double change = r.scalar("/summary/delta_sigma_over_sigma");
  EXPECT_TRUE(std::isfinite(change));
  EXPECT_LT(change, 1e-3);  // far outside the Roche limit: the paper's 1e-5..1e-4 regime
  EXPECT_LT(r.scalar("/summary/max_overlap"), 0.01);
  // The spin period is the one given (30.4 h) to within the settling's redistribution.
  EXPECT_NEAR(r.scalar("/summary/spin_period_start"), 30.4, 0.3);
  const auto distance = r.vector<double>("/encounter/planet_distance");
  EXPECT_NEAR(distance.minCoeff(), 5.6 * 6371e3, 0.01 * 6371e3);
}

TEST_F(ReshapeStage, SameResultForOneAndTwoThreads) {
  // A very short run (600 s of settling, 5.7 -> 5.6 -> 5.7 R_E): the content hash leaves out wall time and threads.
  std::string hashes[2];
  for (int k = 0; k < 2; ++k) {
    const std::string threads = k == 0 ? "1" : "2";
    const auto out = dir_ / (k == 0 ? "t1.h5" : "t2.h5");
    const auto run = run_process(bin("tidepile-reshape") + " --quiet --threads " + threads +
                                 " --set settle_damped=300 --set settle_min=300 --set settle_max=300"
                                 " --set start_distance=5.7 --set end_distance=5.7 --in body=" +
                                 body().string() + " --out " + out.string());
    ASSERT_EQ(run.exit_code, 0) << run.output;
    hashes[k] = artifact::content_hash(out);
  }
  EXPECT_EQ(hashes[0], hashes[1]);
}

TEST_F(ReshapeStage, BadParameterIsAnInputError) {
  const auto run =
      run_process(bin("tidepile-reshape") + " --quiet --set overlap_target=0.5 --in body=" + body().string() +
                  " --out " + (dir_ / "x.h5").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
}
}  // namespace
