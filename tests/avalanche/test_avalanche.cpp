// The avalanche analysis library (issue 7): event detection, displaced grains and their depth,
// height profile, classification — each against synthetic truth.
#include <gtest/gtest.h>

#include "synthetic.hpp"
#include "tidepile/avalanche/analysis.hpp"
#include "tidepile/avalanche/events.hpp"
#include "tidepile/avalanche/motion.hpp"
#include "tidepile/avalanche/shape.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"

using namespace tidepile;
using namespace tidepile::avalanche;
using tidepile::testing::bump;
using tidepile::testing::noisy_baseline;
using tidepile::testing::Pyramid;

namespace {

constexpr double noise_J = 1e-12;
constexpr double noise_spread = 0.3;  // the baseline is within ±30 % of noise_J

const VecX& times_s() {
  static const VecX t = VecX::LinSpaced(401, 0.0, 4000.0);  // every 10 s
  return t;
}

/// Three peaks (1e-9 J at 1000 s, 2e-10 J at 2500 s, 5e-11 J at 3200 s) on the noisy baseline.
VecX three_peaks_J() {
  return noisy_baseline(401, noise_J, noise_spread, 7) + bump(times_s(), 1000, 1e-9, 30) +
         bump(times_s(), 2500, 2e-10, 20) + bump(times_s(), 3200, 5e-11, 40);
}

}  // namespace

TEST(AvalancheEvents, RobustBaselineIsMedianPlusScaledMad) {
  VecX e(5);
  e << 4, 1, 100, 3, 2;  // median 3, deviations 1 2 97 0 1: MAD 1
  EXPECT_DOUBLE_EQ(robust_baseline_J(e, 2.0), 3.0 + 2.0 * 1.4826);
  VecX even(4);
  even << 1, 2, 3, 10;
  EXPECT_DOUBLE_EQ(median(even), 2.5);
}

TEST(AvalancheEvents, FindsExactlyTheKnownPeaksOnANoisyBaseline) {
  const VecX e = three_peaks_J();
  const auto events = find_events(e, robust_baseline_J(e, 5.0), EventRule{});
  ASSERT_EQ(events.size(), 3u);
  const double centre_s[] = {1000, 2500, 3200}, peak_J[] = {1e-9, 2e-10, 5e-11}, sigma_s[] = {30, 20, 40};
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(times_s()(events[k].peak), centre_s[k]);
    EXPECT_NEAR(events[k].peak_J, peak_J[k], noise_spread * noise_J + noise_J);
    // The event spans the bump down to the noise floor (a few sigma each side).
    EXPECT_LT(times_s()(events[k].first), centre_s[k] - 2 * sigma_s[k]);
    EXPECT_GT(times_s()(events[k].first), centre_s[k] - 6 * sigma_s[k]);
    EXPECT_GT(times_s()(events[k].last), centre_s[k] + 2 * sigma_s[k]);
    EXPECT_LT(times_s()(events[k].last), centre_s[k] + 6 * sigma_s[k]);
  }
}

TEST(AvalancheEvents, AQuietSeriesHasNoEvents) {
  const VecX e = noisy_baseline(401, noise_J, noise_spread, 11);
  EXPECT_TRUE(find_events(e, robust_baseline_J(e, 5.0), EventRule{}).empty());
  EXPECT_TRUE(find_events(e, robust_baseline_J(e, 0.0), EventRule{}).empty());  // even at the bare median
}

TEST(AvalancheEvents, TheReferenceLevelSuppressesPeaksWithinIt) {
  const VecX e = three_peaks_J();
  // A reference (no flyby) run that reached 3e-10 J: only the 1e-9 J peak clears 2 x 3e-10 J.
  const auto events = find_events(e, 3e-10, EventRule{});
  ASSERT_EQ(events.size(), 1u);
  EXPECT_DOUBLE_EQ(times_s()(events[0].peak), 1000.0);
  // The absolute floor acts the same way.
  EXPECT_EQ(find_events(e, 0.0, EventRule{1.0, 3e-10}).size(), 1u);
}

// The flyby and its reference share the pile's relaxation after the hold (the same run until the
// forcing differs); measured against the reference at each time, the relaxation is no event and a
// peak the reference does not have is, however small beside the relaxation.
TEST(AvalancheEvents, TheReferenceLevelFollowsTheReferenceInTime) {
  const VecX t = VecX::LinSpaced(41, 0.0, 400.0);
  const VecX relaxation_J = (1e-8 * (-t.array() / 20.0).exp()).matrix() + bump(t, 60, 3e-9, 10);
  LocalRun flyby, reference;
  flyby.series = {t, t, relaxation_J + noisy_baseline(41, noise_J, noise_spread, 5) + bump(t, 300, 4e-10, 20), t,
                  VecX()};
  reference.series = {t, t, relaxation_J + noisy_baseline(41, noise_J, noise_spread, 6), t, VecX()};
  flyby.snapshots.time_s = reference.snapshots.time_s = Eigen::Vector2d(0.0, 400.0);
  const VecX level = reference_level_J(flyby, reference, 10.0, "reference.h5");
  ASSERT_EQ(level.size(), 41);
  EXPECT_DOUBLE_EQ(level(6), reference.series.kinetic_J.segment(5, 3).maxCoeff());  // ±10 s: samples 5..7
  const auto events = find_events(flyby.series.kinetic_J, level, EventRule{});
  ASSERT_EQ(events.size(), 1u);
  EXPECT_DOUBLE_EQ(t(events[0].peak), 300.0);
  // one level for the whole window (the largest the reference reached) would hide it
  EXPECT_TRUE(find_events(flyby.series.kinetic_J, level.maxCoeff(), EventRule{}).empty());
  reference.snapshots.time_s = Eigen::Matrix<double, 1, 1>(0.0);
  EXPECT_THROW(reference_level_J(flyby, reference, 10.0, "reference.h5"), InputError);  // a window needs two snapshots
}

TEST(AvalancheEvents, OverlappingPeaksAreSplitAtTheirLowestPoint) {
  const VecX e = noisy_baseline(401, noise_J, noise_spread, 3) + bump(times_s(), 1000, 1e-9, 50) +
                 bump(times_s(), 1200, 6e-10, 50);  // the dip between them stays far above the noise
  const auto events = find_events(e, robust_baseline_J(e, 5.0), EventRule{});
  ASSERT_EQ(events.size(), 2u);
  EXPECT_DOUBLE_EQ(times_s()(events[0].peak), 1000.0);
  EXPECT_DOUBLE_EQ(times_s()(events[1].peak), 1200.0);
  Eigen::Index dip = 0;
  e.segment(100, 21).minCoeff(&dip);
  EXPECT_EQ(events[0].last, 100 + dip);
  EXPECT_EQ(events[1].first, 100 + dip);
  EXPECT_NEAR(events[1].key_col_J, e(100 + dip), 1e-24);
  // A higher prominence demand merges them into the larger one.
  EXPECT_EQ(find_events(e, robust_baseline_J(e, 5.0), EventRule{5.0, 0.0}).size(), 1u);
}

TEST(AvalancheEvents, BracketingSnapshots) {
  VecX t(4);
  t << 0, 100, 500, 1500;
  EXPECT_EQ(bracket(t, 600, 900).before, 2);
  EXPECT_EQ(bracket(t, 600, 900).after, 3);
  EXPECT_EQ(bracket(t, 500, 1500).before, 2);  // a snapshot at the start or the end brackets it
  EXPECT_EQ(bracket(t, 500, 1500).after, 3);
  EXPECT_EQ(bracket(t, -5, 2000).before, 0);  // clamped to the first and last
  EXPECT_EQ(bracket(t, -5, 2000).after, 3);
}

TEST(AvalancheMotion, KnownDisplacedGrainsWithTheirDepth) {
  const Pyramid p;
  const double r = p.radius_m;
  MatN3 after = p.position_m;
  const Eigen::Index top = p.at(4, 0, 0), buried = p.at(1, 0, 0), ring = p.at(2, 2, 2), under = p.at(2, 1, 0),
                     shaken = p.at(3, 1, 1), floor = p.at(0, 0, 0);
  after(top, 0) += 0.5 * r;      // surface, 0.5 radius
  after(buried, 2) += 0.3 * r;   // under three grains: 6 radii deep
  after(ring, 0) += 0.8 * r;     // on the outside of layer 2: surface
  after(under, 1) += 0.2 * r;    // under layer 3: 2 radii deep
  after(shaken, 1) += 0.05 * r;  // below the threshold
  after(floor, 0) += 5 * r;      // floor spheres are never counted
  const Motion m = motion_between(p.position_m, after, p.grains, MotionRule{});
  ASSERT_EQ(m.count(), 4);
  EXPECT_EQ(m.surface_count(), 2);
  EXPECT_NEAR(m.max_over_radius, 0.8, 1e-12);
  EXPECT_NEAR(m.max_m, 0.8 * r, 1e-12 * r);
  // the slump's mean shift in the floor plane, mass-weighted (the buried grain moved up only)
  const VecX& kg = p.grains.mass_kg;
  const double displaced_kg = kg(top) + kg(buried) + kg(ring) + kg(under);
  EXPECT_NEAR(m.mean_shift_m.x(), (0.5 * kg(top) + 0.8 * kg(ring)) * r / displaced_kg, 1e-15);
  EXPECT_NEAR(m.mean_shift_m.y(), 0.2 * kg(under) * r / displaced_kg, 1e-15);
  const std::map<Eigen::Index, std::tuple<double, double, bool>> truth{
      {top, {0.5, 0.0, true}}, {buried, {0.3, 6.0, false}}, {ring, {0.8, 0.0, true}}, {under, {0.2, 2.0, false}}};
  for (const auto& g : m.displaced) {
    ASSERT_TRUE(truth.count(g.index)) << "grain " << g.index << " was not moved";
    const auto [over, depth, surface] = truth.at(g.index);
    EXPECT_NEAR(g.over_radius, over, 1e-12);
    EXPECT_DOUBLE_EQ(g.depth_over_radius, depth);
    EXPECT_EQ(g.at_surface, surface);
  }
}

TEST(AvalancheMotion, ThresholdsAreStrict) {
  const Pyramid p;
  MatN3 after = p.position_m;
  const Eigen::Index under = p.at(2, 1, 0);  // exactly 2 radii deep
  after(under, 0) += 0.5 * p.radius_m;       // exactly half a radius (all exact in binary)
  EXPECT_EQ(motion_between(p.position_m, after, p.grains, {0.5, 1.0}).count(), 0);  // "more than" the threshold
  EXPECT_EQ(motion_between(p.position_m, after, p.grains, {0.4999, 1.0}).count(), 1);
  EXPECT_FALSE(motion_between(p.position_m, after, p.grains, {0.1, 2.0}).displaced[0].at_surface);  // "less than"
  EXPECT_TRUE(motion_between(p.position_m, after, p.grains, {0.1, 2.0001}).displaced[0].at_surface);
}

TEST(AvalancheShape, HeightProfileAndShapeOfTheStepPyramid) {
  const Pyramid p;
  const double r = p.radius_m;
  EXPECT_DOUBLE_EQ(floor_top_m(p.position_m, p.grains), 2 * r);
  const RadialBins bins = radial_bins(p.position_m, p.position_m, p.grains, 0.0, 0.0, 4 * r);
  ASSERT_EQ(bins.count, 3);  // the farthest centre is a layer-1 corner, 6 sqrt(2) r out
  EXPECT_DOUBLE_EQ(bins.centres_m()(2), 10 * r);
  const VecX h = height_profile_m(p.position_m, p.grains, bins, 2 * r);
  EXPECT_DOUBLE_EQ(h(0), 8 * r);  // the apex grain
  EXPECT_DOUBLE_EQ(h(1), 4 * r);  // layer 2's outer ring
  EXPECT_DOUBLE_EQ(h(2), 2 * r);  // layer 1's corners
  const PileShape shape = pile_shape(p.position_m, p.grains, {0.2, 0.8});
  EXPECT_DOUBLE_EQ(shape.height_m, 8 * r);
  EXPECT_NEAR(shape.axis_x_m, 0.0, 1e-15);
  EXPECT_GT(shape.slope_angle_rad, 0.0);
}

TEST(AvalancheClassification, BoundaryCases) {
  const ClassificationRule rule{1, 0.05, 2.0 * rad_per_deg};
  EXPECT_EQ(classify(0, 100, 0.0, rule), Outcome::none);
  EXPECT_EQ(classify(1, 100, 0.0, rule), Outcome::local_slides);
  EXPECT_EQ(classify(4, 100, 0.0, rule), Outcome::local_slides);
  EXPECT_EQ(classify(5, 100, 0.0, rule), Outcome::avalanche);                 // exactly the fraction
  EXPECT_EQ(classify(1, 100, 2.0 * rad_per_deg, rule), Outcome::avalanche);   // exactly the slope change
  EXPECT_EQ(classify(1, 100, -2.0 * rad_per_deg, rule), Outcome::avalanche);  // either sign
  EXPECT_EQ(classify(1, 100, 1.999 * rad_per_deg, rule), Outcome::local_slides);
  EXPECT_EQ(classify(0, 100, 5.0 * rad_per_deg, rule), Outcome::none);  // nothing displaced: nothing happened
  EXPECT_EQ(classify(2, 100, 0.0, {3, 0.05, 0.0}), Outcome::none);      // below slide_min_grains
  EXPECT_EQ(classify(3, 100, 0.0, {3, 0.05, 0.0}), Outcome::local_slides);
  EXPECT_EQ(classify(1, 100, 0.5, {1, 0.05, 0.0}), Outcome::local_slides);  // slope criterion off
}

// The paper's Eq. 8: θ_C = atan(μ_s) − θ_S. Glass beads (μ_s = 0.43, paper Table 1) on a 21.07°
// pile: θ_C = 23.27° − 21.07° = 2.20°; a frictionless pile has θ_C = −θ_S < 0, so Eq. 8 can never
// call it safe. The largest slope change counts either sign.
TEST(SafetyCheck, CriticalSlopeOfEq8AndTheLargestChangeOfEitherSign) {
  const double deg = M_PI / 180.0;
  VecX slope(5);
  slope << 0.01, 0.012, 0.004, 0.011, 0.01;  // rad: +0.002 then -0.006
  EXPECT_DOUBLE_EQ(max_slope_change_rad(slope), 0.006);
  const SafetyCheck glass = safety_check(0.43, 21.07 * deg, slope);
  EXPECT_NEAR(glass.critical_slope_rad / deg, 23.2677 - 21.07, 1e-4);
  EXPECT_NEAR(glass.margin_rad(), glass.critical_slope_rad - 0.006, 1e-15);
  EXPECT_TRUE(glass.safe());
  const SafetyCheck smooth = safety_check(0.0, 7.3 * deg, slope);
  EXPECT_DOUBLE_EQ(smooth.critical_slope_rad, -7.3 * deg);
  EXPECT_FALSE(smooth.safe());
  EXPECT_FALSE(safety_check(0.43, 21.07 * deg, (slope.array() * 10.0).matrix()).safe());  // 3.4° > 2.2°
}
