#pragma once
#include <vector>

#include "tidepile/core/vec.hpp"

namespace tidepile::frames {

/// Piecewise-cubic Hermite interpolation of a vector time series (N samples × 3). Derivatives are
/// the recorded ones when given (error O(h⁴)), otherwise the three-point non-uniform
/// finite-difference estimates (second-order slopes: error O(h³)). Never the nearest sample
/// (SPEC §4 pitfall).
class CubicSeries {
 public:
  CubicSeries(VecX times_s, MatN3 values);
  CubicSeries(VecX times_s, MatN3 values, MatN3 derivatives);
  /// Value at t, clamped to the recorded interval.
  [[nodiscard]] Vec3 at(double t_s) const;
  [[nodiscard]] double t_begin() const { return times_(0); }
  [[nodiscard]] double t_end() const { return times_(times_.size() - 1); }

 private:
  VecX times_;
  MatN3 values_, slopes_;
};

/// Finite-difference slopes of a sampled series (three-point, second order on non-uniform grids).
MatN3 finite_difference_slopes(const VecX& times_s, const MatN3& values);

/// Removes the 2π jumps of a sequence of angles, so consecutive values differ by less than π.
std::vector<double> unwrap_angles(const std::vector<double>& angles_rad);

/// Interpolation error estimate of a series at its cadence: interpolate the odd samples from the
/// even ones (twice the step) and scale the largest miss by 2⁻³, the error order of the cubic
/// with finite-difference slopes (third order; fourth with recorded derivatives).
double interpolation_error_estimate(const VecX& times_s, const MatN3& values);

}  // namespace tidepile::frames
