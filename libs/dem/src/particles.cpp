#include "tidepile/dem/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <type_traits>

#include "engine_state.hpp"
#include "tidepile/core/constants.hpp"

namespace tidepile::dem {

std::size_t Particles::add(std::int64_t stable_id, const Vec3& position, double radius, double mass, int material_index,
                           bool is_fixed) {
  const double inertia = 0.4 * mass * radius * radius;  // solid sphere
  position_m.push_back(position);
  velocity_m_s.push_back(Vec3::Zero());
  spin_rad_s.push_back(Vec3::Zero());
  radius_m.push_back(radius);
  mass_kg.push_back(mass);
  inertia_kg_m2.push_back(inertia);
  inv_mass_1_kg.push_back(is_fixed ? 0.0 : 1.0 / mass);
  inv_inertia_1_kg_m2.push_back(is_fixed ? 0.0 : 1.0 / inertia);
  material.push_back(material_index);
  fixed.push_back(is_fixed ? 1 : 0);
  id.push_back(stable_id);
  return size() - 1;
}

std::size_t Particles::add_with_density(std::int64_t stable_id, const Vec3& position, double radius,
                                        double density_kg_m3, int material_index, bool is_fixed) {
  const double mass = density_kg_m3 * 4.0 / 3.0 * pi * radius * radius * radius;
  return add(stable_id, position, radius, mass, material_index, is_fixed);
}

namespace {
/// Spreads the low 21 bits of v so that two zero bits separate each.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<std::size_t> morton_order(const std::vector<Vec3>& positions) {
  std::vector<std::size_t> order(positions.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (positions.empty()) return order;
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& x : positions) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const Vec3 scale = (hi - lo).cwiseMax(1e-300).cwiseInverse() * double((1 << 21) - 1);
  std::vector<std::uint64_t> key(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vec3 c = (positions[i] - lo).cwiseProduct(scale);
    key[i] = spread_bits(static_cast<std::uint64_t>(c.x())) | spread_bits(static_cast<std::uint64_t>(c.y())) << 1 |
             spread_bits(static_cast<std::uint64_t>(c.z())) << 2;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  return order;
}

namespace {
/// Sorts idx[lo, hi) along coordinate `axis`, ties by index: a strict total order, so the result does
/// not depend on the sort's implementation.
void sort_along(std::vector<std::size_t>& idx, std::size_t lo, std::size_t hi, const std::vector<Vec3>& x, int axis) {
  std::sort(
      idx.begin() + static_cast<std::ptrdiff_t>(lo), idx.begin() + static_cast<std::ptrdiff_t>(hi),
      [&](std::size_t a, std::size_t b) { return x[a][axis] < x[b][axis] || (x[a][axis] == x[b][axis] && a < b); });
}

/// The axis of the largest extent of the points idx[lo, hi) (the first one on a tie).
int widest_axis(const std::vector<std::size_t>& idx, std::size_t lo, std::size_t hi, const std::vector<Vec3>& x) {
  Vec3 low = x[idx[lo]], high = x[idx[lo]];
  for (std::size_t k = lo; k < hi; ++k) low = low.cwiseMin(x[idx[k]]), high = high.cwiseMax(x[idx[k]]);
  int axis = 0;
  for (int a = 1; a < 3; ++a) {
    if (high[a] - low[a] > high[axis] - low[axis]) axis = a;
  }
  return axis;
}

/// A leaf of the bisection: by z, then y, then x, then index.
void sort_leaf(std::vector<std::size_t>& idx, std::size_t lo, std::size_t hi, const std::vector<Vec3>& x) {
  for (const int axis : {0, 1, 2}) {
    std::stable_sort(idx.begin() + static_cast<std::ptrdiff_t>(lo), idx.begin() + static_cast<std::ptrdiff_t>(hi),
                     [&](std::size_t a, std::size_t b) { return x[a][axis] < x[b][axis]; });
  }
}

/// Pair blocks [first_block, end_block) of `blocks` over m moving points, for the bisection, and
/// the depth of the cut that made them (0: the whole set).
struct BlockRange {
  std::size_t first_block, end_block, blocks, m;
  int depth = 0;
};

/// Grains closer than this many largest radii to a cut between pair blocks may touch, or come within
/// the skin of, a grain across it.
inline constexpr double interface_width_radii = 2.5;

/// Per point: the depth of the shallowest block cut it lies just above (within the interface
/// width, on the side of the higher blocks), or `none` when it lies near none.
struct InterfaceDepth {
  static constexpr int none = 1 << 30;
  std::vector<int> depth;
  double width_m = 0;
};

inline constexpr std::size_t bisection_leaf_points = 8;

/// Recursive coordinate bisection of idx[lo, hi), each range cut across its widest extent: a range
/// spanning several pair blocks at the middle block's first rank (so that every block is one cell of
/// the bisection), one inside a block at its middle, down to leaves of a few points.
void bisect(std::vector<std::size_t>& idx, std::size_t lo, std::size_t hi, const BlockRange& r,
            const std::vector<Vec3>& x, InterfaceDepth& near_cut) {
  const bool spans_blocks = r.end_block - r.first_block > 1;
  if (!spans_blocks && hi - lo <= bisection_leaf_points) return sort_leaf(idx, lo, hi, x);
  const int axis = widest_axis(idx, lo, hi, x);
  sort_along(idx, lo, hi, x, axis);
  if (spans_blocks) {
    const std::size_t middle_block = (r.first_block + r.end_block) / 2;
    const std::size_t cut = middle_block * r.m / r.blocks;
    // the higher blocks' points near the cut: the lower blocks' rows read them
    for (std::size_t k = cut; k < hi && x[idx[k]][axis] - x[idx[cut - 1]][axis] < near_cut.width_m; ++k)
      near_cut.depth[idx[k]] = std::min(near_cut.depth[idx[k]], r.depth);
    bisect(idx, lo, cut, {r.first_block, middle_block, r.blocks, r.m, r.depth + 1}, x, near_cut);
    bisect(idx, cut, hi, {middle_block, r.end_block, r.blocks, r.m, r.depth + 1}, x, near_cut);
    return;
  }
  const std::size_t cut = lo + (hi - lo) / 2;
  bisect(idx, lo, cut, r, x, near_cut);
  bisect(idx, cut, hi, r, x, near_cut);
}

/// Each pair block's points by the depth of the cut they lie above, shallowest first, in their
/// bisection order otherwise: the points a lower thread's rows read are then contiguous, on as few
/// cache lines as they can fill, apart from those no other thread reads.
void interface_first(std::vector<std::size_t>& idx, std::size_t blocks, const InterfaceDepth& near_cut) {
  const std::size_t m = idx.size();
  for (std::size_t b = 0; b < blocks; ++b)
    std::stable_sort(idx.begin() + static_cast<std::ptrdiff_t>(b * m / blocks),
                     idx.begin() + static_cast<std::ptrdiff_t>((b + 1) * m / blocks),
                     [&](std::size_t i, std::size_t j) { return near_cut.depth[i] < near_cut.depth[j]; });
}
}  // namespace

std::vector<std::size_t> engine_order(const Particles& p) {
  std::vector<std::size_t> moving, fixed;
  std::vector<Vec3> fixed_positions;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i] == 0) {
      moving.push_back(i);
    } else {
      fixed.push_back(i);
      fixed_positions.push_back(p.position_m[i]);
    }
  }
  const std::size_t m = moving.size();
  if (m > 0) {
    const std::size_t blocks = std::min(detail::pair_block_count(m), m);
    double largest_radius_m = 0;
    for (const std::size_t i : moving) largest_radius_m = std::max(largest_radius_m, p.radius_m[i]);
    InterfaceDepth near_cut{std::vector<int>(p.size(), InterfaceDepth::none), interface_width_radii * largest_radius_m};
    bisect(moving, 0, m, {0, blocks, blocks, m}, p.position_m, near_cut);
    interface_first(moving, blocks, near_cut);
  }
  std::vector<std::size_t> order = std::move(moving);
  for (const std::size_t k : morton_order(fixed_positions)) order.push_back(fixed[k]);
  return order;
}

Particles reordered(const Particles& p, const std::vector<std::size_t>& order) {
  const auto pick = [&](const auto& column) {
    std::remove_cvref_t<decltype(column)> out;
    out.reserve(order.size());
    for (const std::size_t i : order) out.push_back(column.at(i));
    return out;
  };
  Particles out;
  out.position_m = pick(p.position_m);
  out.velocity_m_s = pick(p.velocity_m_s);
  out.spin_rad_s = pick(p.spin_rad_s);
  out.radius_m = pick(p.radius_m);
  out.mass_kg = pick(p.mass_kg);
  out.inertia_kg_m2 = pick(p.inertia_kg_m2);
  out.inv_mass_1_kg = pick(p.inv_mass_1_kg);
  out.inv_inertia_1_kg_m2 = pick(p.inv_inertia_1_kg_m2);
  out.material = pick(p.material);
  out.fixed = pick(p.fixed);
  out.id = pick(p.id);
  return out;
}

}  // namespace tidepile::dem
