#include "tidepile/campaign/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "tidepile/core/error.hpp"
#include "tidepile/core/rng.hpp"

namespace tidepile::campaign {

Proportion wilson_interval(std::int64_t events, std::int64_t runs, double confidence) {
  if (runs <= 0) return {events, runs, NAN, 0.0, 1.0};
  const double n = static_cast<double>(runs), k = static_cast<double>(events);
  const double z = normal_quantile(0.5 + 0.5 * confidence);
  const double z2 = z * z;
  // Wilson (1927): the p whose score (p̂ - p) / sqrt(p(1-p)/n) is ±z
  const double centre = (k + 0.5 * z2) / (n + z2);
  const double half = z / (n + z2) * std::sqrt(k * (n - k) / n + 0.25 * z2);
  return {events, runs, k / n, std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double normal_quantile(double p) {
  if (!(p > 0 && p < 1)) throw Error(ExitCode::internal, "normal_quantile: p outside (0, 1)");
  // Wichura (1988), AS 241 PPND16: rational approximations, relative accuracy about 1e-16
  const double q = p - 0.5;
  if (std::abs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q *
           (((((((2509.0809287301226727 * r + 33430.575583588128105) * r + 67265.770927008700853) * r +
                45921.953931549871457) *
                   r +
               13731.693765509461125) *
                  r +
              1971.5909503065514427) *
                 r +
             133.14166789178437745) *
                r +
            3.387132872796366608) /
           (((((((5226.495278852545925 * r + 28729.085735721942674) * r + 39307.89580009271061) * r +
                21213.794301586595867) *
                   r +
               5394.1960214247511077) *
                  r +
              687.1870074920579083) *
                 r +
             42.313330701600911252) *
                r +
            1.0);
  }
  double r = std::sqrt(-std::log(q < 0 ? p : 1 - p));
  double x;
  if (r <= 5) {
    r -= 1.6;
    x = (((((((7.7454501427834140764e-4 * r + 0.0227238449892691845833) * r + 0.24178072517745061177) * r +
             1.27045825245236838258) *
                r +
            3.64784832476320460504) *
               r +
           5.7694972214606914055) *
              r +
          4.6303378461565452959) *
             r +
         1.42343711074968357734) /
        (((((((1.05075007164441684324e-9 * r + 5.475938084995344946e-4) * r + 0.0151986665636164571966) * r +
             0.14810397642748007459) *
                r +
            0.68976733498510000455) *
               r +
           1.6763848301838038494) *
              r +
          2.05319162663775882187) *
             r +
         1.0);
  } else {
    r -= 5;
    x = (((((((2.01033439929228813265e-7 * r + 2.71155556874348757815e-5) * r + 0.0012426609473880784386) * r +
             0.026532189526576123093) *
                r +
            0.29656057182850489123) *
               r +
           1.7848265399172913358) *
              r +
          5.4637849111641143699) *
             r +
         6.6579046435011037772) /
        (((((((2.04426310338993978564e-15 * r + 1.4215117583164458887e-7) * r + 1.8463183175100546818e-5) * r +
             7.868691311456132591e-4) *
                r +
            0.0148753612908506148525) *
               r +
           0.13692988092273580531) *
              r +
          0.59983220655588793769) *
             r +
         1.0);
  }
  return q < 0 ? -x : x;
}

double chi_square_survival(double x, double dof) {
  if (x <= 0) return 1.0;
  const double a = 0.5 * dof, y = 0.5 * x;
  const double log_prefactor = a * std::log(y) - y - std::lgamma(a);
  if (y < a + 1) {  // the series of P(a, y), Numerical Recipes gser
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000 && std::abs(term) > 1e-16 * std::abs(sum); ++n) sum += term *= y / (a + n);
    return std::max(0.0, 1.0 - sum * std::exp(log_prefactor));
  }
  // the continued fraction of Q(a, y) by the modified Lentz method, Numerical Recipes gcf
  constexpr double tiny = 1e-300;
  double b = y + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    d = std::abs(d) < tiny ? tiny : d;
    c = b + an / c;
    c = std::abs(c) < tiny ? tiny : c;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return std::exp(log_prefactor) * h;
}

namespace {

/// Pearson's χ² of groups × {event, none}, the runs given as group indices.
double pearson(const std::vector<int>& group_of, const std::vector<bool>& event, int groups) {
  std::vector<double> runs(static_cast<std::size_t>(groups)), hits(static_cast<std::size_t>(groups));
  double total_hits = 0;
  for (std::size_t i = 0; i < group_of.size(); ++i) {
    runs[static_cast<std::size_t>(group_of[i])] += 1;
    hits[static_cast<std::size_t>(group_of[i])] += event[i] ? 1 : 0;
    total_hits += event[i] ? 1 : 0;
  }
  const double n = static_cast<double>(group_of.size()), share = total_hits / n;
  if (share == 0 || share == 1) return 0;  // every run the same: nothing depends on the group
  double chi2 = 0;
  for (std::size_t g = 0; g < runs.size(); ++g) {
    if (runs[g] == 0) continue;
    const double expected_hits = runs[g] * share, expected_misses = runs[g] * (1 - share);
    chi2 += (hits[g] - expected_hits) * (hits[g] - expected_hits) / expected_hits +
            (runs[g] - hits[g] - expected_misses) * (runs[g] - hits[g] - expected_misses) / expected_misses;
  }
  return chi2;
}

}  // namespace

IndependenceTest independence(const std::vector<std::string>& group, const std::vector<bool>& event,
                              std::int64_t permutations, std::uint64_t seed) {
  if (group.size() != event.size()) throw Error(ExitCode::internal, "independence: one group per run");
  std::map<std::string, int> index;
  std::vector<int> group_of;
  for (const auto& g : group) group_of.push_back(index.emplace(g, static_cast<int>(index.size())).first->second);
  IndependenceTest t;
  const int groups = static_cast<int>(index.size());
  t.dof = std::max(0, groups - 1);
  t.statistic = pearson(group_of, event, groups);
  t.p_chi_square = t.dof > 0 ? chi_square_survival(t.statistic, t.dof) : 1.0;
  if (t.dof == 0 || t.statistic == 0) return t;
  Rng rng(seed);
  std::int64_t as_large = 0;
  std::vector<int> shuffled = group_of;
  for (std::int64_t k = 0; k < permutations; ++k) {
    for (std::size_t i = shuffled.size() - 1; i > 0; --i)  // Fisher-Yates on tidepile::Rng
      std::swap(shuffled[i], shuffled[static_cast<std::size_t>(rng.next() % (i + 1))]);
    if (pearson(shuffled, event, groups) >= t.statistic * (1 - 1e-12)) ++as_large;
  }
  t.permutations = permutations;
  t.p_permutation = static_cast<double>(1 + as_large) / static_cast<double>(1 + permutations);
  return t;
}

namespace {

/// The share of simulated campaigns whose χ² test rejects at `alpha`, the levels' probabilities
/// p_low (first half) and p_low + difference; `uniforms` holds one draw per run and trial.
double rejection_share(const std::vector<int>& level_of, int levels, const std::vector<double>& uniforms,
                       double base_rate, double difference, double alpha) {
  const double p_low = std::clamp(base_rate - 0.5 * difference, 0.0, 1.0 - difference);
  const std::size_t n = level_of.size(), trials = uniforms.size() / n;
  std::vector<bool> event(n);
  std::size_t rejected = 0;
  for (std::size_t t = 0; t < trials; ++t) {
    for (std::size_t i = 0; i < n; ++i)
      event[i] = uniforms[t * n + i] < (2 * level_of[i] < levels ? p_low : p_low + difference);
    rejected += chi_square_survival(pearson(level_of, event, levels), levels - 1) < alpha ? 1 : 0;
  }
  return static_cast<double>(rejected) / static_cast<double>(trials);
}

}  // namespace

double detectable_difference(const std::vector<std::int64_t>& runs_per_level, double base_rate, double alpha,
                             double power, std::int64_t trials, std::uint64_t seed) {
  const int levels = static_cast<int>(runs_per_level.size());
  if (levels < 2 || trials < 1) return NAN;
  std::vector<int> level_of;
  for (int l = 0; l < levels; ++l)
    level_of.insert(level_of.end(), static_cast<std::size_t>(runs_per_level[static_cast<std::size_t>(l)]), l);
  Rng rng(seed);
  std::vector<double> uniforms(level_of.size() * static_cast<std::size_t>(trials));
  for (auto& u : uniforms) u = rng.uniform01();
  const auto share = [&](double d) { return rejection_share(level_of, levels, uniforms, base_rate, d, alpha); };
  if (share(1.0) < power) return NAN;
  double low = 0, high = 1;
  for (int i = 0; i < 14; ++i) (share(0.5 * (low + high)) >= power ? high : low) = 0.5 * (low + high);
  return high;
}

}  // namespace tidepile::campaign
