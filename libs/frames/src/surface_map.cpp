#include "tidepile/frames/surface_map.hpp"

#include <cmath>

#include "tidepile/core/constants.hpp"
#include "tidepile/frames/interpolation.hpp"

namespace tidepile::frames {

namespace {

double value_at(const VecX& t, const VecX& y, double at) {
  MatN3 values = MatN3::Zero(y.size(), 3);
  values.col(0) = y;
  return CubicSeries(t, values).at(at).x();
}

}  // namespace

SurfaceMap surface_map(const BodyMotion& motion, const SelfGravityModels& models, SelfGravityModel model,
                       int n_longitudes, int n_latitudes) {
  SurfaceMap map;
  map.longitude_rad = VecX::LinSpaced(n_longitudes, -pi + pi / n_longitudes, pi - pi / n_longitudes);
  map.latitude_rad = VecX::LinSpaced(n_latitudes, -pi / 2 + pi / (2 * n_latitudes), pi / 2 - pi / (2 * n_latitudes));
  map.delta_slope_perigee_rad.resize(n_latitudes, n_longitudes);
  map.max_abs_delta_slope_rad.resize(n_latitudes, n_longitudes);
  map.time_of_max_s.resize(n_latitudes, n_longitudes);
  map.start_slope_rad.resize(n_latitudes, n_longitudes);
  // Each cell is independent and written once: the result does not depend on the thread count.
#pragma omp parallel for schedule(dynamic) collapse(2)
  for (int j = 0; j < n_latitudes; ++j) {
    for (int i = 0; i < n_longitudes; ++i) {
      const double lat = map.latitude_rad(j), lon = map.longitude_rad(i);
      const Vec3 direction(std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat));
      const Site site = site_along("map", direction, models.shape);
      const VecX dtheta = delta_slope_history(motion, site, models.at(site, model), &map.start_slope_rad(j, i));
      const Eigen::Index k = argmax_abs(dtheta);
      map.max_abs_delta_slope_rad(j, i) = std::abs(dtheta(k));
      map.time_of_max_s(j, i) = motion.time_s(k) - motion.perigee_time_s;
      map.delta_slope_perigee_rad(j, i) = value_at(motion.time_s, dtheta, motion.perigee_time_s);
    }
  }
  return map;
}

}  // namespace tidepile::frames
