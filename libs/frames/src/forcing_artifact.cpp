#include "tidepile/frames/forcing_artifact.hpp"

namespace tidepile::frames {

using artifact::DType;

const artifact::Layout& forcing_layout() {
  static const artifact::Layout layout = artifact::with_rows(artifact::Layout{
      "tidepile.forcing",
      1,
      "Local-frame forcing at surface sites through a flyby (paper Eq. 5-8). Vectors in each site's LOC frame "
      "(z outward normal, x east, y north; docs/frames.md). Times are those of flyby.h5; interpolate them with "
      "cubic Hermite (the recorded derivative for omega, finite differences otherwise).",
      {
          {"/time", DType::f64, {-1}, "s", "sample times (flyby.h5's), t = 0 at the imposed perigee", true, true},
          {"/time_from_perigee", DType::f64, {-1}, "s", "time - perigee time", true, true},
          {"/planet_distance", DType::f64, {-1}, "m", "|planet - centre of mass|", true, true},
          {"/gm", DType::f64, {}, "m^3/s^2", "planet GM"},
          {"/perigee_time", DType::f64, {}, "s", "perigee time of the record"},
          {"/site_list", DType::str, {}, "", "the sites, comma-separated, in the order given"},
          {"/self_gravity_model", DType::str, {}, "", "F_A used in F_E: 'spheres' or 'ellipsoid' (resolved)"},
          {"/start_slope/poles", DType::f64, {6}, "rad", "theta at the start of the record at /start_slope/names"},
          {"/start_slope/names", DType::str, {6}, "", "p_x, p_y, p_z, -p_x, -p_y, -p_z"},
          {"/start_slope/level_tolerance", DType::f64, {}, "rad", "a site starting steeper than this is warned of"},
          {"/sites/*/name", DType::str, {}, "", "site as given"},
          {"/sites/*/position_bdy", DType::f64, {3}, "m", "l, the site in BDY"},
          {"/sites/*/position_loc", DType::f64, {3}, "m", "l in LOC axes (from the centre of mass)"},
          {"/sites/*/loc_to_bdy", DType::f64, {3, 3}, "1", "columns: LOC x, y, z in BDY"},
          {"/sites/*/self_gravity", DType::f64, {3}, "m/s^2", "F_A used, LOC"},
          {"/sites/*/self_gravity_spheres", DType::f64, {3}, "m/s^2", "F_A summed over the model's spheres, LOC"},
          {"/sites/*/self_gravity_ellipsoid", DType::f64, {3}, "m/s^2", "F_A of the homogeneous ellipsoid, LOC"},
          {"/sites/*/self_gravity_gradient", DType::f64, {3, 3}, "1/s^2", "dF_A/dr of the ellipsoid, LOC"},
          {"/sites/*/tidal", DType::f64, {-1, 3}, "m/s^2", "F_P - d2R_C/dt2 at the site, LOC", true, true},
          {"/sites/*/centrifugal", DType::f64, {-1, 3}, "m/s^2", "-w x (w x l), LOC", true, true},
          {"/sites/*/ltif", DType::f64, {-1, 3}, "m/s^2", "-(dw/dt) x l, LOC", true, true},
          {"/sites/*/effective_gravity", DType::f64, {-1, 3}, "m/s^2", "F_E, the sum (paper Eq. 7), LOC", true, true},
          {"/sites/*/omega", DType::f64, {-1, 3}, "rad/s", "w in LOC axes", true, true},
          {"/sites/*/omega_dot", DType::f64, {-1, 3}, "rad/s^2", "dw/dt in LOC axes", true, true},
          {"/sites/*/planet_position", DType::f64, {-1, 3}, "m", "planet - centre of mass, LOC axes", true, true},
          {"/sites/*/com_acceleration", DType::f64, {-1, 3}, "m/s^2", "d2R_C/dt2 in LOC axes", true, true},
          {"/sites/*/magnitude", DType::f64, {-1}, "m/s^2", "F = |F_E|", true, true},
          {"/sites/*/slope", DType::f64, {-1}, "rad", "theta: angle of F_E from the inward normal", true, true},
          {"/sites/*/deflection",
           DType::f64,
           {-1},
           "rad",
           "alpha: azimuth of F_E's tangential part, unwrapped",
           true,
           true},
          {"/sites/*/delta_slope", DType::f64, {-1}, "rad", "theta(t) - theta(t_start)", true, true},
          {"/sites/*/tidal_magnitude", DType::f64, {-1}, "m/s^2", "|F_P - d2R_C/dt2|", true, true},
          {"/sites/*/max_abs_delta_slope", DType::f64, {}, "rad", "largest |delta theta| over the record"},
          {"/sites/*/time_of_max", DType::f64, {}, "s", "its time from perigee"},
          {"/sites/*/strong_duration",
           DType::f64,
           {},
           "s",
           "interval around the peak where |tidal| >= strong_fraction x its peak"},
          {"/poles/*/delta_slope", DType::f64, {-1}, "rad", "delta theta at the pole", true, true},
          {"/summary/*/max_abs_delta_slope", DType::f64, {}, "rad", "largest |delta theta| at the pole p_x, p_y, p_z"},
          {"/summary/*/time_of_max", DType::f64, {}, "s", "its time from perigee"},
          {"/summary/*/strong_duration", DType::f64, {}, "s", "strong-perturbation duration at the pole"},
          {"/map/longitude", DType::f64, {-1}, "rad", "cell-centre longitudes (columns)"},
          {"/map/latitude", DType::f64, {-1}, "rad", "cell-centre planetocentric latitudes (rows)"},
          {"/map/delta_slope_perigee", DType::f64, {-1, -1}, "rad", "delta theta at perigee", true, true},
          {"/map/max_abs_delta_slope", DType::f64, {-1, -1}, "rad", "max |delta theta| over the record", true, true},
          {"/map/time_of_max", DType::f64, {-1, -1}, "s", "its time from perigee", true, true},
          {"/map/start_slope", DType::f64, {-1, -1}, "rad", "theta at the start of the record (how level)", true, true},
          {"/summary/max_abs_delta_slope", DType::f64, {}, "rad", "largest |delta theta| over the map and time"},
          {"/summary/latitude_of_max", DType::f64, {}, "rad", "where"},
          {"/summary/longitude_of_max", DType::f64, {}, "rad", "where"},
          {"/summary/time_of_max", DType::f64, {}, "s", "when, from perigee"},
      }},
      {{"/time", "samples"}, {"/time_from_perigee", "samples"}, {"/planet_distance", "samples"}, {"/sites/*/", "samples"}, {"/poles/*/", "samples"}, {"/map/latitude", "latitudes"}, {"/map/delta_slope_perigee", "latitudes"}, {"/map/max_abs_delta_slope", "latitudes"}, {"/map/time_of_max", "latitudes"}, {"/map/start_slope", "latitudes"}});
  return layout;
}

}  // namespace tidepile::frames
