#pragma once
#include "tidepile/core/vec.hpp"
#include "tidepile/frames/site_forcing.hpp"

namespace tidepile::frames {

/// Slope-angle change over the surface: a longitude × latitude grid of cell centres
/// (λ_i = −180° + (i + ½)·360°/n_lon, φ_j = −90° + (j + ½)·180°/n_lat, planetocentric directions
/// in BDY projected onto the ellipsoid). Rows are latitudes, columns longitudes.
struct SurfaceMap {
  VecX longitude_rad, latitude_rad;
  Eigen::MatrixXd delta_slope_perigee_rad;  ///< Δθ at the perigee time (cubic interpolation in time)
  Eigen::MatrixXd max_abs_delta_slope_rad;  ///< max over the record of |Δθ|
  Eigen::MatrixXd time_of_max_s;            ///< its time from perigee
  Eigen::MatrixXd start_slope_rad;          ///< θ at the start of the record: how level the ground is
};

SurfaceMap surface_map(const BodyMotion& motion, const SelfGravityModels& models, SelfGravityModel model,
                       int n_longitudes, int n_latitudes);

}  // namespace tidepile::frames
