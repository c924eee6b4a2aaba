#include "tidepile/avalanche/motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tidepile::avalanche {

Eigen::Index Grains::free_count() const { return size() - static_cast<Eigen::Index>(fixed.cast<int>().sum()); }

std::int64_t Motion::surface_count() const {
  return std::count_if(displaced.begin(), displaced.end(), [](const DisplacedGrain& g) { return g.at_surface; });
}

double surface_height_m(const MatN3& x, const Grains& g, double x_m, double y_m) {
  double top = -std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < g.size(); ++j) {
    if (g.fixed(j)) continue;
    const double rho2 = std::pow(x(j, 0) - x_m, 2) + std::pow(x(j, 1) - y_m, 2);
    const double r2 = g.radius_m(j) * g.radius_m(j);
    if (rho2 < r2) top = std::max(top, x(j, 2) + std::sqrt(r2 - rho2));
  }
  return top;
}

double depth_below_surface_m(const MatN3& x, const Grains& g, Eigen::Index i) {
  // The vertical line through i's centre meets i itself at its top, so the depth is never negative.
  return surface_height_m(x, g, x(i, 0), x(i, 1)) - (x(i, 2) + g.radius_m(i));
}

Motion motion_between(const MatN3& before, const MatN3& after, const Grains& g, const MotionRule& rule) {
  Motion m;
  double displaced_kg = 0;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    if (g.fixed(i)) continue;
    const double moved_m = (after.row(i) - before.row(i)).norm();
    const double over_radius = moved_m / g.radius_m(i);
    m.max_m = std::max(m.max_m, moved_m);
    m.max_over_radius = std::max(m.max_over_radius, over_radius);
    if (over_radius <= rule.threshold_over_radius) continue;
    const double depth = depth_below_surface_m(before, g, i) / g.radius_m(i);
    m.displaced.push_back({i, over_radius, depth, depth < rule.surface_depth_over_radius});
    m.mean_shift_m += g.mass_kg(i) * (after.row(i).head<2>() - before.row(i).head<2>()).transpose();
    displaced_kg += g.mass_kg(i);
  }
  if (displaced_kg > 0) m.mean_shift_m /= displaced_kg;
  return m;
}

}  // namespace tidepile::avalanche
