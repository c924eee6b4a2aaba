#include "tidepile/frames/interpolation.hpp"

#include <algorithm>
#include <cmath>

#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"

namespace tidepile::frames {

MatN3 finite_difference_slopes(const VecX& t, const MatN3& v) {
  const Eigen::Index n = t.size();
  MatN3 d(n, 3);
  if (n < 2) return MatN3::Zero(n, 3);
  if (n == 2) {
    d.row(0) = d.row(1) = (v.row(1) - v.row(0)) / (t(1) - t(0));
    return d;
  }
  // Three-point Lagrange derivative at node i from nodes (a, b, c) = the nearest three.
  const auto three_point = [&](Eigen::Index a, Eigen::Index b, Eigen::Index c, Eigen::Index at) {
    const double ta = t(a), tb = t(b), tc = t(c), x = t(at);
    const double wa = (2 * x - tb - tc) / ((ta - tb) * (ta - tc));
    const double wb = (2 * x - ta - tc) / ((tb - ta) * (tb - tc));
    const double wc = (2 * x - ta - tb) / ((tc - ta) * (tc - tb));
    return (wa * v.row(a) + wb * v.row(b) + wc * v.row(c)).eval();
  };
  d.row(0) = three_point(0, 1, 2, 0);
  for (Eigen::Index i = 1; i + 1 < n; ++i) d.row(i) = three_point(i - 1, i, i + 1, i);
  d.row(n - 1) = three_point(n - 3, n - 2, n - 1, n - 1);
  return d;
}

CubicSeries::CubicSeries(VecX times_s, MatN3 values)
    : times_(std::move(times_s)), values_(std::move(values)), slopes_(finite_difference_slopes(times_, values_)) {}

CubicSeries::CubicSeries(VecX times_s, MatN3 values, MatN3 derivatives)
    : times_(std::move(times_s)), values_(std::move(values)), slopes_(std::move(derivatives)) {
  if (times_.size() < 2 || values_.rows() != times_.size() || slopes_.rows() != times_.size())
    throw Error(ExitCode::internal, "CubicSeries: times, values and derivatives differ in length");
}

Vec3 CubicSeries::at(double t_s) const {
  const double t = std::clamp(t_s, t_begin(), t_end());
  const auto upper = std::upper_bound(times_.data(), times_.data() + times_.size(), t);
  const Eigen::Index k = std::clamp<Eigen::Index>(upper - times_.data() - 1, 0, times_.size() - 2);
  const double h = times_(k + 1) - times_(k), s = (t - times_(k)) / h;
  // Cubic Hermite basis on [t_k, t_k+1].
  const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
  const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
  return (h00 * values_.row(k) + h10 * h * slopes_.row(k) + h01 * values_.row(k + 1) + h11 * h * slopes_.row(k + 1))
      .transpose();
}

std::vector<double> unwrap_angles(const std::vector<double>& angles) {
  std::vector<double> out(angles);
  for (std::size_t i = 1; i < out.size(); ++i) {
    const double jump = out[i] - out[i - 1];
    out[i] -= 2 * pi * std::round(jump / (2 * pi));
  }
  return out;
}

double interpolation_error_estimate(const VecX& t, const MatN3& v) {
  const Eigen::Index n = t.size();
  if (n < 7) return 0.0;
  const Eigen::Index m = (n + 1) / 2;
  VecX te(m);
  MatN3 ve(m, 3);
  for (Eigen::Index i = 0; i < m; ++i) {
    te(i) = t(std::min(2 * i, n - 1));
    ve.row(i) = v.row(std::min(2 * i, n - 1));
  }
  const CubicSeries coarse(te, ve);
  double worst = 0.0;
  for (Eigen::Index i = 1; i < n; i += 2) worst = std::max(worst, (coarse.at(t(i)) - v.row(i).transpose()).norm());
  return worst / 8.0;
}

}  // namespace tidepile::frames
