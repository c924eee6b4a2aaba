#pragma once
// Synthetic truth for the avalanche tests: a step pyramid of touching equal spheres whose surface
// and depths are known exactly, and kinetic-energy series with known peaks on a noisy baseline.
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <tuple>

#include "tidepile/avalanche/motion.hpp"

namespace tidepile::testing {

/// Grains of radius r on a square grid of spacing 2r: a fixed floor layer (|i|, |j| <= 4) at z = r,
/// then free layers L = 1..4 at z = (2L + 1) r with |i|, |j| <= 4 - L. In a column the grains touch,
/// so a grain of layer L under a column whose top layer is T lies (T - L) 2r below the surface.
struct Pyramid {
  double radius_m = 1.0 / 64.0;  // a power of two: every coordinate is exact
  MatN3 position_m;
  avalanche::Grains grains;
  std::map<std::tuple<int, int, int>, Eigen::Index> index;  ///< (layer, i, j) -> row
  [[nodiscard]] Eigen::Index at(int layer, int i, int j) const { return index.at({layer, i, j}); }
  [[nodiscard]] Eigen::Index free_count() const { return grains.free_count(); }
  static constexpr int layers = 4;

  Pyramid() {
    std::vector<std::tuple<int, int, int>> cells;
    for (int layer = 0; layer <= layers; ++layer)
      for (int i = -(layers - layer); i <= layers - layer; ++i)
        for (int j = -(layers - layer); j <= layers - layer; ++j) cells.emplace_back(layer, i, j);
    const auto n = static_cast<Eigen::Index>(cells.size());
    position_m.resize(n, 3);
    grains.radius_m = VecX::Constant(n, radius_m);
    grains.mass_kg = VecX::Constant(n, 1e-2);
    grains.fixed.resize(n);
    grains.id.resize(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const auto [layer, i, j] = cells[static_cast<std::size_t>(k)];
      position_m.row(k) << 2 * i * radius_m, 2 * j * radius_m, (2 * layer + 1) * radius_m;
      grains.fixed(k) = layer == 0;
      grains.id(k) = 1000 + k;
      index[cells[static_cast<std::size_t>(k)]] = k;
    }
  }
};

/// A noisy baseline: level × (1 + spread × u), u uniform in [-1, 1), from a fixed seed.
inline VecX noisy_baseline(Eigen::Index n, double level_J, double spread, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX e(n);
  for (Eigen::Index k = 0; k < n; ++k) e(k) = level_J * (1.0 + spread * u(rng));
  return e;
}

/// A Gaussian bump of the given peak energy centred on `centre_s`.
inline VecX bump(const VecX& time_s, double centre_s, double peak_J, double sigma_s) {
  return (peak_J * (-(time_s.array() - centre_s).square() / (2 * sigma_s * sigma_s)).exp()).matrix();
}

}  // namespace tidepile::testing
