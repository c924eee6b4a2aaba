#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace tidepile::campaign {

/// A proportion of runs with an event, and its confidence interval.
struct Proportion {
  std::int64_t events = 0, runs = 0;
  double estimate = 0, low = 0, high = 0;  ///< events / runs; the interval's bounds
};

/// Wilson's score interval (Wilson 1927; Newcombe 1998, method 3) at two-sided `confidence`:
/// it stays inside [0, 1] and keeps its coverage for the few runs and the proportions near 0 or
/// 1 that a campaign's cases give, where the normal approximation does not.
Proportion wilson_interval(std::int64_t events, std::int64_t runs, double confidence);

/// The standard normal quantile Φ⁻¹(p), 0 < p < 1 (Wichura 1988, algorithm AS 241, PPND16).
double normal_quantile(double p);

/// P(X >= x) for X ~ χ² with `dof` degrees of freedom: the regularized upper incomplete gamma
/// Q(dof/2, x/2), by its series or its continued fraction (Press et al., Numerical Recipes §6.2).
double chi_square_survival(double x, double dof);

/// Whether runs have events independently of which group (a site, a trajectory set) they are in.
struct IndependenceTest {
  double statistic = 0;      ///< Pearson's χ² of the groups × {event, none} table
  int dof = 0;               ///< groups with runs - 1 (0: nothing to test)
  double p_chi_square = 1;   ///< from the χ² distribution (unreliable for expected counts < 5)
  double p_permutation = 1;  ///< the share of relabellings with a statistic at least as large
  std::int64_t permutations = 0;
};

/// Pearson's χ² test of the 2 × G table and a permutation test of it: the group labels are
/// shuffled among the runs `permutations` times with a fixed `seed` (tidepile::Rng), so the same
/// table gives the same p-value; p = (1 + #{χ²_perm ≥ χ²_obs}) / (1 + permutations).
IndependenceTest independence(const std::vector<std::string>& group, const std::vector<bool>& event,
                              std::int64_t permutations, std::uint64_t seed);

/// The power a campaign's design gives its test of independence: the smallest difference in event
/// probability between the two halves of the levels (the first half at p_low, the rest at p_low +
/// difference, centred on `base_rate` where [0, 1] allows) that Pearson's χ² test at level `alpha`
/// detects in a share `power` of simulated campaigns with the same runs per level. Simulated with
/// common random numbers (tidepile::Rng, `seed`: the same draws for every difference, so the
/// power rises smoothly with it and bisection finds it); NaN when even a difference of 1 is
/// detected less often (too few runs).
double detectable_difference(const std::vector<std::int64_t>& runs_per_level, double base_rate, double alpha,
                             double power, std::int64_t trials, std::uint64_t seed);

}  // namespace tidepile::campaign
