// The stages end to end: tidepile-rubblepile -> body.h5 -> tidepile-flyby -> flyby.h5, read back.
#include <gtest/gtest.h>

#include <filesystem>

#include "body_fixtures.hpp"
#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/body/layouts.hpp"

namespace {
using namespace tidepile;
using namespace tidepile::body;
using tidepile::testing::bin;
using tidepile::testing::run_process;

class Stages : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("tidepile-body-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(Stages, AttitudeRecoveredFromTheMarkersAgreesWithTheQuaternion) {
  const auto body_h5 = dir_ / "body.h5", flyby_h5 = dir_ / "flyby.h5";
  const auto made = run_process(bin("tidepile-rubblepile") + " --quiet --out " + body_h5.string());
  ASSERT_EQ(made.exit_code, 0) << made.output;
  const auto flown = run_process(bin("tidepile-flyby") + " --quiet --set trajectory=3 --in body=" + body_h5.string() +
                                 " --out " + flyby_h5.string());
  ASSERT_EQ(flown.exit_code, 0) << flown.output;

  const artifact::Reader r(flyby_h5, flyby_layout());
  const MatN3 centre = r.matrix<double>("/centre/position");
  const auto q = r.matrix<double>("/attitude/quaternion");
  const auto markers = r.matrix<double>("/markers/position");
  const MatN3 body_markers = r.matrix<double>("/markers/body_position");
  ASSERT_GT(centre.rows(), 1000);
  double worst = 0;
  for (Eigen::Index i = 0; i < centre.rows(); ++i) {
    MatN3 relative(3, 3);
    for (int k = 0; k < 3; ++k) relative.row(k) = markers.block<1, 3>(i, 3 * k) - centre.row(i);
    const Quat stored(q(i, 0), q(i, 1), q(i, 2), q(i, 3));
    worst = std::max(worst, attitude_angle_rad(attitude_from_markers(body_markers, relative), stored));
  }
  EXPECT_LT(worst, 1e-9);

  // At perigee the planet lies along the trajectory's body axis (trajectory 3: +x).
  const VecX time = r.vector<double>("/time");
  const Eigen::Index perigee = std::find(time.data(), time.data() + time.size(), 0.0) - time.data();
  ASSERT_LT(perigee, time.size());
  const Quat qp(q(perigee, 0), q(perigee, 1), q(perigee, 2), q(perigee, 3));
  const Vec3 planet = r.matrix<double>("/planet/position").row(perigee).transpose();
  const Vec3 seen = qp.conjugate() * Vec3((planet - centre.row(perigee).transpose()).normalized());
  EXPECT_LT((seen - Vec3::UnitX()).norm(), 1e-12);
  EXPECT_EQ(r.string("/spin/epoch"), "perigee");
}

TEST_F(Stages, BadParametersExitWithCodeTwoAndNameTheKey) {
  const auto body_h5 = dir_ / "body.h5";
  ASSERT_EQ(
      run_process(bin("tidepile-rubblepile") + " --quiet --set sphere_count=300 --out " + body_h5.string()).exit_code,
      0);
  const auto slow = run_process(bin("tidepile-flyby") + " --set perigee_speed=3000 --in body=" + body_h5.string() +
                                " --out " + (dir_ / "f.h5").string());
  EXPECT_EQ(slow.exit_code, 2);
  EXPECT_NE(slow.output.find("perigee_speed"), std::string::npos) << slow.output;
  const auto unbound = run_process(bin("tidepile-flyby") +
                                   " --set perigee_speed=4000 --set start_distance=40 --in body=" + body_h5.string() +
                                   " --out " + (dir_ / "f.h5").string());
  EXPECT_EQ(unbound.exit_code, 2);
  EXPECT_NE(unbound.output.find("start_distance"), std::string::npos) << unbound.output;
  // Issue 29, item 15: a perigee inside the planet, or a record that starts inside the perigee.
  const std::string flyby =
      bin("tidepile-flyby") + " --in body=" + body_h5.string() + " --out " + (dir_ / "f.h5").string();
  tidepile::testing::expect_refused(flyby + " --set perigee_distance=0.5",
                                    "'perigee_distance': found 0.5, expected more than 1 planet radius");
  tidepile::testing::expect_refused(flyby + " --set start_distance=3",
                                    "'start_distance': found 3.0, expected more than perigee_distance");
}

}  // namespace
