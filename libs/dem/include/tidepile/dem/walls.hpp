#pragma once
#include <string>
#include <tuple>
#include <vector>

#include "tidepile/core/vec.hpp"

namespace tidepile::dem {

// Each wall type answers one question: the point of its surface closest to a sphere centre.
// The contact is then that of a sphere of infinite mass and infinite radius touching there
// (SPEC §4), so every wall uses the particle–particle model unchanged. Walls are thin,
// two-sided surfaces and do not move.

/// Infinite plane through `point` with unit `normal`.
struct PlaneWall {
  Vec3 point_m;
  Vec3 normal;
  int material = 0;
  [[nodiscard]] Vec3 closest_point(const Vec3& x) const { return x - ((x - point_m).dot(normal)) * normal; }
};

/// Flat disk of radius `radius_m` centred at `centre_m`, unit `normal`.
struct DiskWall {
  Vec3 centre_m;
  Vec3 normal;
  double radius_m = 0;
  int material = 0;
  [[nodiscard]] Vec3 closest_point(const Vec3& x) const;
};

/// Lateral surface of a finite cylinder: axis through `base_m` along unit `axis`, from height 0 to
/// `length_m`, radius `radius_m` (open ends; add disks to close them).
struct CylinderWall {
  Vec3 base_m;
  Vec3 axis;
  double radius_m = 0;
  double length_m = 0;
  int material = 0;
  [[nodiscard]] Vec3 closest_point(const Vec3& x) const;
};

/// Lateral surface of a cone frustum (a funnel): axis through `base_m` along unit `axis`, radius
/// `radius_base_m` at height 0 and `radius_top_m` at height `length_m`.
struct ConeWall {
  Vec3 base_m;
  Vec3 axis;
  double radius_base_m = 0;
  double radius_top_m = 0;
  double length_m = 0;
  int material = 0;
  [[nodiscard]] Vec3 closest_point(const Vec3& x) const;
};

/// All walls of a scene, one vector per type: the driver loops over each type with its own
/// inlined closest_point, and an empty vector costs nothing.
struct WallSet {
  std::tuple<std::vector<PlaneWall>, std::vector<DiskWall>, std::vector<CylinderWall>, std::vector<ConeWall>> walls;
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] bool empty() const { return size() == 0; }
  void add(const PlaneWall& w) { std::get<0>(walls).push_back(w); }
  void add(const DiskWall& w) { std::get<1>(walls).push_back(w); }
  void add(const CylinderWall& w) { std::get<2>(walls).push_back(w); }
  void add(const ConeWall& w) { std::get<3>(walls).push_back(w); }
};

/// Walls by name (registry): "plane" {px,py,pz,nx,ny,nz}, "disk" {cx,cy,cz,nx,ny,nz,R},
/// "cylinder" {bx,by,bz,ax,ay,az,R,L}, "cone" {bx,by,bz,ax,ay,az,R_base,R_top,L}; directions are
/// normalised. Throws InputError naming the expected parameters.
void add_wall_by_name(WallSet& set, const std::string& type, const std::vector<double>& parameters, int material);

}  // namespace tidepile::dem
