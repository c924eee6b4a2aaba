#pragma once
// The pile's shape before and after the encounter, and the classification of what happened
// (docs/avalanche.md).
#include <Eigen/Core>
#include <cstdint>

#include "tidepile/avalanche/motion.hpp"
#include "tidepile/core/vec.hpp"
#include "tidepile/granular/pile_metrics.hpp"

namespace tidepile::avalanche {

/// Level heights are measured from: the mean top of the floor spheres, 0 (the plane) when there are none.
double floor_top_m(const MatN3& position_m, const Grains& grains);

/// The figures of granular::measure_pile (docs/sandpile.md) that describe the shape.
struct PileShape {
  double axis_x_m = 0, axis_y_m = 0;
  double height_m = 0;          ///< highest grain top above the floor top
  double outline_radius_m = 0;  ///< 95th percentile of the grains' reach from the axis
  double slope_angle_rad = 0;   ///< θ_S of the cone fitted to the surface grains
};
PileShape pile_shape(const MatN3& position_m, const Grains& grains, granular::ConeFitBand band);

/// Radial bins about a vertical axis: edges 0, w, 2w, ... up to `outer_m` (at least one bin).
struct RadialBins {
  double axis_x_m = 0, axis_y_m = 0, width_m = 0;
  Eigen::Index count = 1;
  [[nodiscard]] VecX centres_m() const;
};
/// Bins of width `width_m` about the axis that reach every free grain of both snapshots.
RadialBins radial_bins(const MatN3& before_m, const MatN3& after_m, const Grains& grains, double axis_x_m,
                       double axis_y_m, double width_m);

/// h(r): in each bin, the highest grain top above the floor top among the free grains whose centre
/// lies in the bin; 0 where the bin holds none.
VecX height_profile_m(const MatN3& position_m, const Grains& grains, const RadialBins& bins, double floor_top_m);

enum class Outcome : std::int64_t { none = 0, local_slides = 1, avalanche = 2 };
const char* to_string(Outcome outcome);

struct ClassificationRule {
  std::int64_t slide_min_grains = 1;      ///< local slides from this many displaced grains
  double avalanche_fraction = 0.05;       ///< avalanche from this fraction of the free grains displaced ...
  double avalanche_slope_change_rad = 0;  ///< ... or from this change of the mean slope angle (either way)
};

/// none / local slides / avalanche, from the grains displaced over the encounter and the slope change.
Outcome classify(std::int64_t displaced_grains, std::int64_t free_grains, double slope_change_rad,
                 const ClassificationRule& rule);

}  // namespace tidepile::avalanche
