#pragma once
#include <cstdint>
#include <vector>

#include "tidepile/core/vec.hpp"

namespace tidepile::dem {

/// Spheres as a structure of arrays (one std::vector per attribute, index = internal order).
/// Fixed spheres carry inverse mass and inverse inertia zero: they take part in contacts and
/// the integrator never moves them, without a branch in the hot loops.
struct Particles {
  std::vector<Vec3> position_m;
  std::vector<Vec3> velocity_m_s;
  std::vector<Vec3> spin_rad_s;  ///< angular velocity
  std::vector<double> radius_m;
  std::vector<double> mass_kg;
  std::vector<double> inertia_kg_m2;  ///< moment of inertia about the centre (2/5 m r² for a solid sphere)
  std::vector<double> inv_mass_1_kg;  ///< 0 for fixed spheres
  std::vector<double> inv_inertia_1_kg_m2;
  std::vector<int> material;  ///< index into the scene's material list
  std::vector<std::uint8_t> fixed;
  std::vector<std::int64_t> id;  ///< stable id, kept through export/import

  [[nodiscard]] std::size_t size() const { return position_m.size(); }

  /// Appends a solid sphere (I = 2/5 m r²) at rest; returns its index.
  std::size_t add(std::int64_t stable_id, const Vec3& position, double radius, double mass, int material_index,
                  bool is_fixed);
  /// Appends a solid sphere of the given density; returns its index.
  std::size_t add_with_density(std::int64_t stable_id, const Vec3& position, double radius, double density_kg_m3,
                               int material_index, bool is_fixed);
};

/// Permutation that orders points along a Morton (Z-order) curve: apply once when a scene is built
/// (before ids are fixed) for cache locality; measured in docs/BENCHMARKS.md.
std::vector<std::size_t> morton_order(const std::vector<Vec3>& positions);

/// The order the engine runs a scene fastest in: the moving spheres first, by recursive coordinate
/// bisection whose cells at the top levels are the engine's pair blocks (each block a compact
/// region, a thread's share of blocks one too), then the fixed ones along a Morton curve. Far fewer
/// pairs then cross a block or a thread's share, and each core keeps its grains' data
/// (docs/BENCHMARKS.md: the local stage on 2 threads). Within a block the grains near a cut from
/// lower blocks come first (those of the shallowest cut first), so that the grains another thread's
/// rows read fill few cache lines of their own. order[k] is the index, in p, of the sphere that goes
/// k-th.
std::vector<std::size_t> engine_order(const Particles& p);

/// The spheres of p in the order `order` (order[k]: index in p of the k-th), every attribute kept.
Particles reordered(const Particles& p, const std::vector<std::size_t>& order);

}  // namespace tidepile::dem
