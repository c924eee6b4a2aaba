// The truncated power law of grain radii (paper §2.1): the exponent solve and the inverse-CDF sample,
// against the analytic distribution.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "tidepile/core/default_scene.hpp"
#include "tidepile/granular/radius_distribution.hpp"

namespace {
using namespace tidepile;
using namespace tidepile::granular;

/// Mean and variance of p(r) ∝ r^q on [a, b] by direct quadrature (independent of the closed form).
std::pair<double, double> moments_by_quadrature(double a, double b, double q) {
  const int n = 200000;
  double w = 0, m1 = 0, m2 = 0;
  for (int k = 0; k < n; ++k) {
    const double r = a + (b - a) * (k + 0.5) / n;
    const double p = std::pow(r, q);
    w += p;
    m1 += p * r;
    m2 += p * r * r;
  }
  const double mean = m1 / w;
  return {mean, m2 / w - mean * mean};
}

/// Sample mean and bounds for a law: the mean within 5 standard errors (a false alarm has
/// probability 6e-7), every radius inside [min, max], and the extremes within the distance from
/// the bounds that n draws miss with probability below 1e-6.
void expect_sample_matches(const PowerLawRadii& law, double expected_mean) {
  const std::size_t n = 40000;
  Rng rng(7);
  const std::vector<double> r = sample_radii(law, n, rng);
  const auto [mean, variance] = moments_by_quadrature(law.min_m, law.max_m, law.exponent);
  EXPECT_NEAR(mean, expected_mean, 1e-9);
  const double sample_mean = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(n);
  EXPECT_NEAR(sample_mean, expected_mean, 5.0 * std::sqrt(variance / static_cast<double>(n)));
  const auto [lo, hi] = std::minmax_element(r.begin(), r.end());
  EXPECT_GE(*lo, law.min_m);
  EXPECT_LE(*hi, law.max_m);
  // P(no draw below F^-1(u)) = (1 - u)^n < 1e-6 for u = 14/n.
  const double u = 14.0 / static_cast<double>(n);
  EXPECT_LT(*lo, law.quantile(u));
  EXPECT_GT(*hi, law.quantile(1.0 - u));
}

TEST(RadiusDistribution, DefaultMeanIsTheMidpointSoTheExponentIsZero) {
  namespace s = default_scene;
  const PowerLawRadii law = power_law_with_mean(s::grain_radius_min_m, s::grain_radius_max_m, s::grain_radius_mean_m);
  EXPECT_NEAR(law.exponent, 0.0, 1e-9);
  expect_sample_matches(law, s::grain_radius_mean_m);
}

TEST(RadiusDistribution, SampleMeanAndBoundsMatchASteepLaw) {
  const PowerLawRadii law = power_law_with_mean(0.0117, 0.0175, 0.0138);
  EXPECT_LT(law.exponent, -3.0);
  EXPECT_NEAR(law.mean_m(), 0.0138, 1e-12);
  expect_sample_matches(law, 0.0138);
  // Across the special exponents -1 and -2 the closed form stays continuous.
  for (const double q : {-1.0, -2.0}) {
    const PowerLawRadii special{0.0117, 0.0175, q};
    EXPECT_NEAR(special.mean_m(), moments_by_quadrature(0.0117, 0.0175, q).first, 1e-10);
    EXPECT_NEAR(special.quantile(special.cdf(0.015)), 0.015, 1e-12);
  }
}

}  // namespace
