#pragma once
// The paper's safety check (Eq. 8): a conical pile of resting slope θ_S and friction μ_s avalanches
// once the effective-gravity slope changes by more than θ_C = atan(μ_s) − θ_S (after Brown et al.
// 1966). The check against the largest slope change the pile met at its site.
#include "tidepile/core/vec.hpp"

namespace tidepile::avalanche {

struct SafetyCheck {
  double mu_s = 0;
  double resting_slope_rad = 0;     ///< θ_S of the pile at the window's start (cone fit)
  double critical_slope_rad = 0;    ///< θ_C = atan(μ_s) − θ_S; < 0: Eq. 8 cannot call the pile safe
  double max_slope_change_rad = 0;  ///< max over the window of |θ(t) − θ(window start)| at the site
  [[nodiscard]] double margin_rad() const { return critical_slope_rad - max_slope_change_rad; }
  [[nodiscard]] bool safe() const { return margin_rad() > 0; }  ///< what Eq. 8 predicts: no avalanche
};

/// Largest |θ(t) − θ(t₀)| of a slope series (0 for fewer than 2 samples).
double max_slope_change_rad(const VecX& slope_rad);

SafetyCheck safety_check(double mu_s, double resting_slope_rad, const VecX& window_slope_rad);

}  // namespace tidepile::avalanche
