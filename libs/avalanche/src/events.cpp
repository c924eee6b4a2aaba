#include "tidepile/avalanche/events.hpp"

#include <algorithm>
#include <cmath>

namespace tidepile::avalanche {

namespace {

/// Lowest value met walking from the peak in direction `step` until a strictly higher sample or the end.
double lowest_before_higher(const VecX& e, Eigen::Index peak, Eigen::Index step) {
  double lowest = e(peak);
  for (Eigen::Index j = peak + step; j >= 0 && j < e.size() && e(j) <= e(peak); j += step)
    lowest = std::min(lowest, e(j));
  return lowest;
}

/// Topographic key col (the prominence definition of scipy.signal.peak_prominences).
double key_col_J(const VecX& e, Eigen::Index peak) {
  return std::max(lowest_before_higher(e, peak, -1), lowest_before_higher(e, peak, +1));
}

/// Walks from the peak in direction `step` to the first sample at or below its level, stopping at `limit`.
Eigen::Index edge(const VecX& e, Eigen::Index peak, Eigen::Index step, Eigen::Index limit, const VecX& level) {
  Eigen::Index j = peak;
  while (j != limit && e(j) > level(j)) j += step;
  return j;
}

/// Index of the lowest sample in [a, b] (the first of equal ones).
Eigen::Index lowest_between(const VecX& e, Eigen::Index a, Eigen::Index b) {
  Eigen::Index at = 0;
  e.segment(a, b - a + 1).minCoeff(&at);
  return a + at;
}

/// Neighbouring events whose energy does not fall back to the level are split at their lowest sample.
void set_extents(const VecX& e, const VecX& level, std::vector<Event>& events) {
  for (std::size_t k = 0; k < events.size(); ++k) {
    const Eigen::Index left = k > 0 ? lowest_between(e, events[k - 1].peak, events[k].peak) : 0;
    const Eigen::Index right =
        k + 1 < events.size() ? lowest_between(e, events[k].peak, events[k + 1].peak) : e.size() - 1;
    events[k].first = edge(e, events[k].peak, -1, left, level);
    events[k].last = edge(e, events[k].peak, +1, right, level);
  }
}

}  // namespace

double median(const VecX& values) {
  if (values.size() == 0) return 0.0;
  std::vector<double> v(values.data(), values.data() + values.size());
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double upper = v[mid];
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
}

double robust_baseline_J(const VecX& kinetic_J, double mad_factor) {
  const double centre = median(kinetic_J);
  const double mad = median((kinetic_J.array() - centre).abs().matrix());
  // 1.4826 · MAD estimates the standard deviation of Gaussian noise (documented in docs/avalanche.md).
  return centre + mad_factor * 1.4826 * mad;
}

std::vector<Event> find_events(const VecX& e, const VecX& baseline_J, const EventRule& rule) {
  const VecX level = baseline_J.cwiseMax(rule.energy_floor_J);
  std::vector<Event> events;
  for (Eigen::Index i = 1; i + 1 < e.size(); ++i) {
    if (!(e(i) > e(i - 1) && e(i) >= e(i + 1))) continue;
    const double col = key_col_J(e, i);
    if (e(i) > (1.0 + rule.relative_prominence) * std::max(col, level(i))) events.push_back({i, i, i, e(i), col});
  }
  set_extents(e, level, events);
  return events;
}

std::vector<Event> find_events(const VecX& e, double baseline_J, const EventRule& rule) {
  return find_events(e, VecX::Constant(e.size(), baseline_J), rule);
}

Bracket bracket(const VecX& t, double start_s, double end_s) {
  const auto* begin = t.data();
  const auto* end = t.data() + t.size();
  const auto* after_start = std::upper_bound(begin, end, start_s);  // first snapshot later than the start
  const auto* at_end = std::lower_bound(begin, end, end_s);         // first at or after the end
  Bracket b;
  b.before = std::max<Eigen::Index>(0, (after_start - begin) - 1);
  b.after = std::min<Eigen::Index>(t.size() - 1, at_end - begin);
  return b;
}

}  // namespace tidepile::avalanche
