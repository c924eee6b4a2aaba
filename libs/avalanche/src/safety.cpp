#include "tidepile/avalanche/safety.hpp"

#include "tidepile/frames/forcing.hpp"

namespace tidepile::avalanche {

double max_slope_change_rad(const VecX& slope_rad) {
  if (slope_rad.size() < 2) return 0.0;
  return (slope_rad.array() - slope_rad(0)).abs().maxCoeff();
}

SafetyCheck safety_check(double mu_s, double resting_slope_rad, const VecX& window_slope_rad) {
  return {mu_s, resting_slope_rad, frames::critical_slope_rad(mu_s, resting_slope_rad),
          max_slope_change_rad(window_slope_rad)};
}

}  // namespace tidepile::avalanche
