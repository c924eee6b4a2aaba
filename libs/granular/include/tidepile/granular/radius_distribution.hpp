#pragma once
#include <cstddef>
#include <vector>

#include "tidepile/core/rng.hpp"

namespace tidepile::granular {

/// Truncated power law of grain radii: density p(r) ∝ r^exponent on [min_m, max_m] (paper §2.1).
struct PowerLawRadii {
  double min_m = 0;
  double max_m = 0;
  double exponent = 0;

  /// Mean radius E[r] = ∫ r p(r) dr, in closed form (no special cases at exponent -1 or -2).
  [[nodiscard]] double mean_m() const;
  /// Cumulative distribution F(r) = P(R <= r).
  [[nodiscard]] double cdf(double radius_m) const;
  /// Inverse of the CDF, F^-1(u) for u in [0, 1]: the hand-written transform of a uniform variate.
  [[nodiscard]] double quantile(double u) const;
};

/// The exponent whose truncated power law on [min, max] has the given mean (bisection: the mean
/// rises monotonically with the exponent). InputError unless min < mean < max.
PowerLawRadii power_law_with_mean(double min_m, double max_m, double mean_m);

/// `count` radii by inverse-CDF transform of tidepile::Rng::uniform01 (portable: no std:: distributions).
std::vector<double> sample_radii(const PowerLawRadii& law, std::size_t count, Rng& rng);

}  // namespace tidepile::granular
