#pragma once
// Which grains moved between two snapshots, by how much, and how deep below the pile surface they
// were (docs/avalanche.md). Positions in LOC: z up, floor plane at z = 0.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tidepile/core/vec.hpp"

namespace tidepile::avalanche {

/// The grains of a local run, in the order of its snapshots (local.h5 /grains).
struct Grains {
  VecX radius_m, mass_kg;
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> fixed;  ///< 1: floor sphere (never analysed)
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> id;
  [[nodiscard]] Eigen::Index size() const { return radius_m.size(); }
  [[nodiscard]] Eigen::Index free_count() const;
};

struct MotionRule {
  double threshold_over_radius = 0.1;      ///< displaced: moved more than this many of its radii
  double surface_depth_over_radius = 1.0;  ///< at the surface: less than this many radii below it
};

/// One displaced grain.
struct DisplacedGrain {
  Eigen::Index index = 0;        ///< row in the snapshots
  double over_radius = 0;        ///< displacement / radius
  double depth_over_radius = 0;  ///< depth below the surface in the earlier snapshot / radius
  bool at_surface = false;
};

/// What moved between two snapshots.
struct Motion {
  std::vector<DisplacedGrain> displaced;
  double max_m = 0, max_over_radius = 0;  ///< over all free grains, displaced or not
  /// The displaced grains' mass-weighted mean displacement in the floor plane (LOC x, y): where a
  /// slump went (paper §3.4: "slumping toward the receding planet"); zero when none moved.
  Eigen::Vector2d mean_shift_m = Eigen::Vector2d::Zero();
  [[nodiscard]] std::int64_t count() const { return static_cast<std::int64_t>(displaced.size()); }
  [[nodiscard]] std::int64_t surface_count() const;
};

/// Height of the pile surface straight above (x, y): the highest point of any free grain's sphere
/// on that vertical line; −infinity when the line meets none.
double surface_height_m(const MatN3& position_m, const Grains& grains, double x_m, double y_m);

/// How far the top of grain i lies below the surface above its centre (0 when nothing covers it).
double depth_below_surface_m(const MatN3& position_m, const Grains& grains, Eigen::Index i);

/// Free grains displaced by more than the threshold between `before_m` and `after_m`, with their
/// depth in `before_m`; and the largest displacement of any free grain.
Motion motion_between(const MatN3& before_m, const MatN3& after_m, const Grains& grains, const MotionRule& rule);

}  // namespace tidepile::avalanche
