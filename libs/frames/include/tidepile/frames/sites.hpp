#pragma once
#include <string>
#include <vector>

#include "tidepile/core/vec.hpp"
#include "tidepile/frames/local_frame.hpp"

namespace tidepile::frames {

/// The body's bounding ellipsoid placed in BDY: semi-axes along the construction frame's axes,
/// which the principal-axis rotation maps to BDY (body.h5 /shape and /mass_properties).
struct BodyShape {
  Vec3 semi_axes_m;         ///< (a, b, c) in the construction frame
  Vec3 construction_com_m;  ///< centre of mass in the construction frame
  Mat3 construction_axes;   ///< columns: BDY axes in the construction frame
  [[nodiscard]] Vec3 to_bdy(const Vec3& construction_point) const;
  [[nodiscard]] Vec3 direction_to_construction(const Vec3& bdy_direction) const {
    return construction_axes * bdy_direction;
  }
};

/// A surface site and its LOC frame.
struct Site {
  std::string name;           ///< as given ("p_y", "-p_x", "lat:10:lon:45", "dir:1:1:0")
  std::string key;            ///< HDF5-safe group name ("p_y", "mp_x", "lat_10_lon_m45", "dir_1_1_0")
  Vec3 construction_point_m;  ///< on the ellipsoid, construction frame (for the ellipsoid's field)
  LocalFrame frame;           ///< origin l and axes, in BDY
};

/// Parses a comma-separated site list: poles p_x, p_y, p_z and their negatives -p_x, …;
/// lat:LAT:lon:LON (degrees, planetocentric direction in BDY); dir:X:Y:Z (a BDY direction).
/// Each is placed where the ray from the centre along its direction meets the ellipsoid.
/// InputError naming the token for anything else.
std::vector<Site> parse_sites(const std::string& list, const BodyShape& shape);

/// The site whose BDY direction is `direction_bdy` (used for map points and poles).
Site site_along(const std::string& name, const Vec3& direction_bdy, const BodyShape& shape);

}  // namespace tidepile::frames
