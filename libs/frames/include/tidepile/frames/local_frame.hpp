#pragma once
#include "tidepile/core/vec.hpp"

namespace tidepile::frames {

/// The LOC frame of a surface site (SPEC §2): origin at the site l (BDY), z along the outward
/// surface normal, x "east" and y "north" with respect to the body's z axis:
///   x = normalize(ẑ_BDY × n), y = n × x, z = n.
/// At the two points where n ∥ ẑ_BDY (the ±p_z poles) east is undefined; there
///   x = normalize(ŷ_BDY × n), which gives x = x̂_BDY, y = ŷ_BDY at +p_z and x = −x̂_BDY, y = ŷ_BDY at −p_z.
/// The convention is documented in docs/frames.md.
struct LocalFrame {
  Vec3 origin_bdy;  ///< l: the site in BDY
  Mat3 loc_to_bdy;  ///< columns: x, y, z of LOC in BDY (orthonormal, det +1)
  [[nodiscard]] Vec3 to_loc(const Vec3& v_bdy) const { return loc_to_bdy.transpose() * v_bdy; }
  [[nodiscard]] Vec3 to_bdy(const Vec3& v_loc) const { return loc_to_bdy * v_loc; }
};

LocalFrame make_local_frame(const Vec3& site_bdy, const Vec3& outward_normal_bdy);

}  // namespace tidepile::frames
