#pragma once
#include <cstddef>
#include <functional>

#include "tidepile/dem/particles.hpp"

namespace tidepile::granular {

/// Which surface grains the cone is fitted to: heights above the floor top within
/// [band_low, band_high] × the pile height (leaves out the rounded apex and the runout toe).
struct ConeFitBand {
  double low = 0.2;
  double high = 0.8;
};

/// Shape and contact figures of a settled pile, measured from positions and radii alone
/// (independently of the engine's own contact lists). Method in docs/sandpile.md.
struct PileMetrics {
  double axis_x_m = 0, axis_y_m = 0;      ///< pile axis: horizontal centroid of the free grains
  double height_m = 0;                    ///< highest grain top above the floor top
  double base_radius_m = 0;               ///< 95th percentile of (horizontal distance to the axis + radius)
  double slope_angle_rad = 0;             ///< θ_S of the cone fitted to the surface grains
  double slope_angle_stderr_rad = 0;      ///< standard error of θ_S from the fit's residuals
  double cone_fit_rms_m = 0;              ///< rms residual of the fit
  double cone_base_radius_m = 0;          ///< where the fitted cone meets the floor top
  std::size_t surface_grains = 0;         ///< grains with no free grain directly above their centre
  std::size_t fitted_grains = 0;          ///< surface grains within the fit band
  double coordination_number = 0;         ///< contacts per free grain (grains, floor spheres and the plane)
  double max_overlap_fraction = 0;        ///< largest overlap / smaller radius (pairs) or / radius (plane)
  double min_bottom_height_m = 0;         ///< lowest free-grain bottom z - r (>= 0 when above the plane)
  double max_distance_from_centre_m = 0;  ///< largest horizontal distance of a free-grain centre from the origin
};

/// `floor_top_m`: the level heights are measured from (mean top of the floor spheres).
PileMetrics measure_pile(const dem::Particles& particles, double floor_top_m, ConeFitBand band = {});

/// The share of a region that free grains fill, sampled at Halton points (bases 2, 3, 5), one per
/// spacing³ of the box [low, high]: of the points for which `inside` holds, those within a free
/// grain. NaN when no point is inside.
double solid_fraction(const dem::Particles& particles, const Vec3& low_m, const Vec3& high_m, double spacing_m,
                      const std::function<bool(const Vec3&)>& inside);

/// The solid fraction of a pile's core (docs/sandpile.md): within half the fitted cone's base radius
/// of the axis, at least two largest radii above the floor top and below the fitted cone's surface
/// (measured along its normal), one sample per (half the smallest radius)³. NaN when no cone was fitted
/// or the core is empty (a mound lower than four radii).
double core_solid_fraction(const dem::Particles& particles, const PileMetrics& metrics, double floor_top_m);

}  // namespace tidepile::granular
