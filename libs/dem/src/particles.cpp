#include "tidepile/dem/particles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <type_traits>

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

std::vector<std::size_t> engine_order(const Particles& p) {
  std::vector<std::size_t> order;
  order.reserve(p.size());
  for (const std::uint8_t fixed : {std::uint8_t{0}, std::uint8_t{1}}) {
    std::vector<std::size_t> group;
    std::vector<Vec3> positions;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.fixed[i] != fixed) continue;
      group.push_back(i);
      positions.push_back(p.position_m[i]);
    }
    for (const std::size_t k : morton_order(positions)) order.push_back(group[k]);
  }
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
