#include "tidepile/core/carlson.hpp"

#include <algorithm>
#include <cmath>

namespace tidepile {

double carlson_rd(double x, double y, double z) {
  // Duplication: each step shrinks the spread of (x, y, z) by 4 and keeps R_D's value, up to
  // the accumulated sum; the truncation error of the series scales as tolerance⁶ (Carlson 1995).
  constexpr double tolerance = 1.0e-3;
  double sum = 0.0, factor = 1.0, mean = 0.0, dx = 0.0, dy = 0.0, dz = 0.0;
  for (;;) {
    const double sx = std::sqrt(x), sy = std::sqrt(y), sz = std::sqrt(z);
    const double lambda = sx * (sy + sz) + sy * sz;
    sum += factor / (sz * (z + lambda));
    factor *= 0.25;
    x = 0.25 * (x + lambda);
    y = 0.25 * (y + lambda);
    z = 0.25 * (z + lambda);
    mean = 0.2 * (x + y + 3.0 * z);
    dx = (mean - x) / mean;
    dy = (mean - y) / mean;
    dz = (mean - z) / mean;
    if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) < tolerance) break;
  }
  const double ea = dx * dy, eb = dz * dz, ec = ea - eb, ed = ea - 6.0 * eb, ee = ed + ec + ec;
  const double series = 1.0 + ed * (-3.0 / 14.0 + 9.0 / 88.0 * ed - 9.0 / 52.0 * dz * ee) +
                        dz * (ee / 6.0 + dz * (-9.0 / 22.0 * ec + 3.0 / 26.0 * dz * ea));
  return 3.0 * sum + factor * series / (mean * std::sqrt(mean));
}

}  // namespace tidepile
