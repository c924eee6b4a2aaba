#include "tidepile/granular/radius_distribution.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tidepile/core/error.hpp"

namespace tidepile::granular {

namespace {

/// expm1(x)/x, continuous at x = 0: the factor that removes the s = 0 special case below.
double expm1_over_x(double x) { return x == 0.0 ? 1.0 : std::expm1(x) / x; }

/// ∫_a^b r^(s-1) dr = (b^s - a^s)/s = a^s ln(b/a) expm1(s ln(b/a))/(s ln(b/a)); at s = 0 it is ln(b/a).
double power_integral(double a, double b, double s) {
  const double log_ratio = std::log(b / a);
  return std::pow(a, s) * log_ratio * expm1_over_x(s * log_ratio);
}

}  // namespace

double PowerLawRadii::mean_m() const {
  // E[r] = ∫ r^(q+1) dr / ∫ r^q dr over [a, b], q = exponent.
  return power_integral(min_m, max_m, exponent + 2.0) / power_integral(min_m, max_m, exponent + 1.0);
}

double PowerLawRadii::cdf(double radius_m) const {
  if (radius_m <= min_m) return 0.0;
  if (radius_m >= max_m) return 1.0;
  return power_integral(min_m, radius_m, exponent + 1.0) / power_integral(min_m, max_m, exponent + 1.0);
}

double PowerLawRadii::quantile(double u) const {
  // Solve F(r) = u with s = q + 1, L = ln(b/a): (r/a)^s = 1 + u expm1(s L), so
  // r = a exp(log1p(u expm1(s L)) / s); at s = 0 the law is log-uniform, r = a exp(u L).
  const double s = exponent + 1.0;
  const double log_ratio = std::log(max_m / min_m);
  const double log_r_over_a = s == 0.0 ? u * log_ratio : std::log1p(u * std::expm1(s * log_ratio)) / s;
  return std::clamp(min_m * std::exp(log_r_over_a), min_m, max_m);
}

PowerLawRadii power_law_with_mean(double min_m, double max_m, double mean_m) {
  if (!(min_m > 0 && min_m < mean_m && mean_m < max_m))
    throw InputError(InputProblem{"parameters", "radius_mean",
                                  fmt::format("{} with radius_min {} and radius_max {}", mean_m, min_m, max_m),
                                  "0 < radius_min < radius_mean < radius_max"});
  // The mean tends to min (max) as the exponent goes to -inf (+inf); widen until bracketed.
  double lo = -8.0, hi = 8.0;
  while (PowerLawRadii{min_m, max_m, lo}.mean_m() > mean_m) lo *= 2.0;
  while (PowerLawRadii{min_m, max_m, hi}.mean_m() < mean_m) hi *= 2.0;
  for (int iteration = 0; iteration < 200 && hi - lo > 1e-13 * std::max(1.0, std::abs(lo)); ++iteration) {
    const double mid = 0.5 * (lo + hi);
    (PowerLawRadii{min_m, max_m, mid}.mean_m() < mean_m ? lo : hi) = mid;
  }
  return {min_m, max_m, 0.5 * (lo + hi)};
}

std::vector<double> sample_radii(const PowerLawRadii& law, std::size_t count, Rng& rng) {
  std::vector<double> radii(count);
  for (double& r : radii) r = law.quantile(rng.uniform01());
  return radii;
}

}  // namespace tidepile::granular
