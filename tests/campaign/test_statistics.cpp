// The campaign statistics (issue 32) against published values: Wilson intervals from Newcombe
// (1998, Table I, method 3), chi-square critical values from the standard tables, normal quantiles,
// and tests of independence on tables whose answer is known.
#include <gtest/gtest.h>

#include <cmath>

#include "tidepile/campaign/statistics.hpp"

using namespace tidepile::campaign;

TEST(Statistics, NormalQuantilesOfTheTables) {
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normal_quantile(0.95), 1.6448536269514722, 1e-14);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(normal_quantile(0.001), -3.090232306167813, 1e-13);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-11);  // the tail branch
}

// Newcombe (1998), "Two-sided confidence intervals for the single proportion", Table I, the
// Wilson score interval at 95 %: 81/263, 15/148, 0/20, 1/29.
TEST(Statistics, WilsonIntervalsAsNewcombeTabulatesThem) {
  const struct {
    int k, n;
    double low, high;
  } cases[] = {{81, 263, 0.2553, 0.3662}, {15, 148, 0.0624, 0.1605}, {0, 20, 0.0, 0.1611}, {1, 29, 0.0061, 0.1718}};
  for (const auto& c : cases) {
    const Proportion p = wilson_interval(c.k, c.n, 0.95);
    EXPECT_NEAR(p.low, c.low, 5e-5) << c.k << "/" << c.n;
    EXPECT_NEAR(p.high, c.high, 5e-5) << c.k << "/" << c.n;
    EXPECT_DOUBLE_EQ(p.estimate, static_cast<double>(c.k) / c.n);
  }
  const Proportion none = wilson_interval(0, 0, 0.9);
  EXPECT_TRUE(std::isnan(none.estimate));
  EXPECT_EQ(none.low, 0.0);
  EXPECT_EQ(none.high, 1.0);
}

// The 5 % critical values of the chi-square tables (1 and 10 degrees of freedom), and two values
// from scipy.stats.chi2.sf, a second implementation (the series and the continued fraction).
TEST(Statistics, ChiSquareSurvivalAgainstTheTables) {
  EXPECT_NEAR(chi_square_survival(3.841458820694124, 1), 0.05, 1e-12);
  EXPECT_NEAR(chi_square_survival(18.307038053275146, 10), 0.05, 1e-12);
  EXPECT_NEAR(chi_square_survival(0.5, 3), 0.9188914116546758, 1e-12);
  EXPECT_NEAR(chi_square_survival(100, 4) / 9.836624224615988e-21, 1.0, 1e-9);
  EXPECT_EQ(chi_square_survival(0, 2), 1.0);
}

namespace {

struct Runs {
  std::vector<std::string> group;
  std::vector<bool> event;
  void add(const std::string& g, int events, int runs) {
    for (int i = 0; i < runs; ++i) group.push_back(g), event.push_back(i < events);
  }
};

}  // namespace

// A table built with a strong site dependence is rejected; one without is not: events in every
// site alike give chi-square 0 and p = 1.
TEST(Statistics, IndependenceRejectsASiteDependenceAndAcceptsNone) {
  Runs strong;
  strong.add("p_x", 9, 10);
  strong.add("p_y", 1, 10);
  strong.add("p_z", 5, 10);
  const auto dependent = independence(strong.group, strong.event, 4999, 1);
  EXPECT_EQ(dependent.dof, 2);
  EXPECT_NEAR(dependent.statistic, 12.8, 1e-12);  // by hand: expected 5 of 10 in each site
  EXPECT_LT(dependent.p_chi_square, 0.01);
  EXPECT_LT(dependent.p_permutation, 0.01);
  Runs alike;
  alike.add("p_x", 3, 10);
  alike.add("p_y", 3, 10);
  alike.add("p_z", 3, 10);
  const auto independent = independence(alike.group, alike.event, 4999, 1);
  EXPECT_EQ(independent.statistic, 0.0);
  EXPECT_EQ(independent.p_chi_square, 1.0);
  EXPECT_EQ(independent.p_permutation, 1.0);
}

// With counts large enough for the chi-square approximation the permutation p agrees with it; the
// same seed gives the same p.
TEST(Statistics, ThePermutationPMatchesChiSquareWhereItHolds) {
  Runs r;
  r.add("A", 30, 60);
  r.add("B", 22, 60);
  r.add("C", 38, 60);
  const auto t = independence(r.group, r.event, 19999, 7);
  EXPECT_NEAR(t.p_permutation, t.p_chi_square, 0.01) << t.statistic;
  EXPECT_EQ(independence(r.group, r.event, 19999, 7).p_permutation, t.p_permutation);
}

// The design's power against the normal approximation of the two-proportion test (Fleiss, Levin &
// Paik 2003, Eq. 4.14): two levels of n runs, p = 0.5 -/+ d/2, two-sided alpha, power 1 - beta:
// d = z(1 - alpha/2) sqrt(2 pq / n) + z(1 - beta) sqrt((p1 q1 + p2 q2) / n).
TEST(Statistics, TheDetectableDifferenceOfTwoLevelsIsTheTwoProportionTests) {
  const double n = 200, alpha = 0.10, power = 0.80;
  double d = 0.12;
  for (int i = 0; i < 20; ++i) {  // the formula's fixed point: p1 q1 + p2 q2 depends on d
    const double p1 = 0.5 - 0.5 * d, p2 = 0.5 + 0.5 * d;
    d = normal_quantile(1 - 0.5 * alpha) * std::sqrt(2 * 0.25 / n) +
        normal_quantile(power) * std::sqrt((p1 * (1 - p1) + p2 * (1 - p2)) / n);
  }
  EXPECT_NEAR(d, 0.124, 0.001);
  EXPECT_NEAR(detectable_difference({200, 200}, 0.5, alpha, power, 4000, 3), d, 0.01);
  // more runs detect less; one run per level can never reject at 10 % (chi-square 2 on 1 dof: p = 0.157)
  EXPECT_GT(detectable_difference({12, 12, 12}, 0.3, alpha, power, 2000, 3),
            detectable_difference({48, 48, 48}, 0.3, alpha, power, 2000, 3));
  EXPECT_TRUE(std::isnan(detectable_difference({1, 1}, 0.5, alpha, power, 500, 3)));
}
