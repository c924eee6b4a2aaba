#pragma once
#include <functional>
#include <vector>

#include "tidepile/core/vec.hpp"

namespace tidepile::granular {

/// The rigid rough floor (paper §2.1): a monolayer of spheres resting on the plane z = 0
/// (centre height = radius), close packed in a disk of radius `disk_radius_m` about the origin.
struct RoughFloor {
  std::vector<Vec3> centre_m;
  std::vector<double> radius_m;
  double disk_radius_m = 0;
  double coverage = 0;  ///< Σ π r² / (π R²): fraction of the disk covered by the spheres' sections
  [[nodiscard]] double mean_top_m() const;  ///< mean height of the spheres' tops, the level pile heights start at
};

/// Dense random 2-D packing by sequential deposition (greedy growth from the centre, after Visscher &
/// Bolsterli 1972 and Bennett 1972, in 2-D): each new disk, radius from `next_radius`, is put at the
/// site closest to the centre where it touches two placed disks and overlaps none. Growth stops when
/// that site lies outside the disk (centre further than R - r). Deterministic for a given radius stream.
RoughFloor build_rough_floor(double disk_radius_m, double radius_min_m, double radius_max_m,
                             const std::function<double()>& next_radius);

}  // namespace tidepile::granular
