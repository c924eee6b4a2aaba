#pragma once
// Particles binned in cubes, for the neighbour lookups of the quiescence code (grain_sleep.cpp,
// free_spin.cpp): a lookup costs the 27 cubes around a point, not the whole scene.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "tidepile/dem/particles.hpp"

namespace tidepile::dem::detail {

/// The particles binned in cubes of side `cell_m`: every particle within `cell_m` of a point lies in
/// one of the 27 cubes around it.
class Bins {
 public:
  Bins(const Particles& p, double cell_m) : cell_m_(cell_m) {
    for (std::size_t j = 0; j < p.size(); ++j) cells_[key(p.position_m[j])].push_back(j);
  }
  template <class F>
  void around(const Vec3& x, F&& visit) const {
    const auto c = coords(x);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(pack(c[0] + dx, c[1] + dy, c[2] + dz));
          if (it != cells_.end())
            for (const std::size_t j : it->second) visit(j);
        }
  }

 private:
  [[nodiscard]] std::array<std::int64_t, 3> coords(const Vec3& x) const {
    return {static_cast<std::int64_t>(std::floor(x.x() / cell_m_)),
            static_cast<std::int64_t>(std::floor(x.y() / cell_m_)),
            static_cast<std::int64_t>(std::floor(x.z() / cell_m_))};
  }
  static std::int64_t pack(std::int64_t a, std::int64_t b, std::int64_t c) {
    // 21 bits a coordinate: cells of a centimetre cover ±10 km
    constexpr std::int64_t span = std::int64_t{1} << 21;
    return ((a + span / 2) * span + (b + span / 2)) * span + (c + span / 2);
  }
  [[nodiscard]] std::int64_t key(const Vec3& x) const {
    const auto c = coords(x);
    return pack(c[0], c[1], c[2]);
  }
  double cell_m_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

/// The largest radius of the particles (of the free grains alone when free_only).
inline double largest_radius_m(const Particles& p, bool free_only) {
  double r = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!(free_only && p.fixed[i])) r = std::max(r, p.radius_m[i]);
  return r;
}

}  // namespace tidepile::dem::detail
