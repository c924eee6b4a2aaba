#include "tidepile/dem/walls.hpp"

#include <algorithm>
#include <cmath>

#include "tidepile/core/error.hpp"

namespace tidepile::dem {
namespace {

/// Unit vector in the plane normal to `axis` pointing from the axis towards x (any fixed one on the axis).
Vec3 radial_direction(const Vec3& offset_from_axis, const Vec3& axis) {
  const double r = offset_from_axis.norm();
  if (r > 0) return offset_from_axis / r;
  return axis.unitOrthogonal();
}

}  // namespace

Vec3 DiskWall::closest_point(const Vec3& x) const {
  const Vec3 rel = x - centre_m;
  const Vec3 in_plane = rel - rel.dot(normal) * normal;
  const double r = in_plane.norm();
  if (r <= radius_m) return centre_m + in_plane;
  return centre_m + (radius_m / r) * in_plane;  // the rim
}

Vec3 CylinderWall::closest_point(const Vec3& x) const {
  const Vec3 rel = x - base_m;
  const double h = rel.dot(axis);
  const Vec3 radial = radial_direction(rel - h * axis, axis);
  return base_m + std::clamp(h, 0.0, length_m) * axis + radius_m * radial;
}

Vec3 ConeWall::closest_point(const Vec3& x) const {
  const Vec3 rel = x - base_m;
  const double h = rel.dot(axis);
  const Vec3 radial_vec = rel - h * axis;
  const Vec3 radial = radial_direction(radial_vec, axis);
  // closest point of the generating segment (0, r_base)–(L, r_top) in the (height, radius) half-plane
  const double seg_h = length_m, seg_r = radius_top_m - radius_base_m;
  const double t =
      std::clamp((h * seg_h + (radial_vec.norm() - radius_base_m) * seg_r) / (seg_h * seg_h + seg_r * seg_r), 0.0, 1.0);
  return base_m + (t * seg_h) * axis + (radius_base_m + t * seg_r) * radial;
}

std::size_t WallSet::size() const {
  return std::apply([](const auto&... v) { return (v.size() + ...); }, walls);
}

void add_wall_by_name(WallSet& set, const std::string& type, const std::vector<double>& q, int material) {
  const auto need = [&](std::size_t n, const char* layout) {
    if (q.size() != n) {
      throw InputError(InputProblem{"", "wall." + type, std::to_string(q.size()) + " numbers",
                                    std::to_string(n) + " numbers: " + layout});
    }
  };
  const auto vec = [&](std::size_t at) { return Vec3(q[at], q[at + 1], q[at + 2]); };
  if (type == "plane") {
    need(6, "point x y z, normal x y z");
    set.add(PlaneWall{vec(0), vec(3).normalized(), material});
  } else if (type == "disk") {
    need(7, "centre x y z, normal x y z, radius");
    set.add(DiskWall{vec(0), vec(3).normalized(), q[6], material});
  } else if (type == "cylinder") {
    need(8, "base x y z, axis x y z, radius, length");
    set.add(CylinderWall{vec(0), vec(3).normalized(), q[6], q[7], material});
  } else if (type == "cone") {
    need(9, "base x y z, axis x y z, radius at base, radius at top, length");
    set.add(ConeWall{vec(0), vec(3).normalized(), q[6], q[7], q[8], material});
  } else {
    throw InputError(InputProblem{"", "wall", "'" + type + "'", "one of plane, disk, cylinder, cone"});
  }
}

}  // namespace tidepile::dem
