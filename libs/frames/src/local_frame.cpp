#include "tidepile/frames/local_frame.hpp"

#include "tidepile/core/error.hpp"

namespace tidepile::frames {

LocalFrame make_local_frame(const Vec3& site_bdy, const Vec3& outward_normal_bdy) {
  const double length = outward_normal_bdy.norm();
  if (!(length > 0) || !std::isfinite(length))
    throw InputError(InputProblem{"", "surface normal", "a zero or non-finite vector", "a direction"});
  const Vec3 z = outward_normal_bdy / length;
  Vec3 east = Vec3::UnitZ().cross(z);
  // Below this the site is within ~1e-9 rad of a z pole: east is ill-defined, use the pole rule.
  if (east.norm() < 1e-9) east = Vec3::UnitY().cross(z);
  const Vec3 x = east.normalized();
  const Vec3 y = z.cross(x);
  LocalFrame frame{site_bdy, Mat3::Zero()};
  frame.loc_to_bdy.col(0) = x;
  frame.loc_to_bdy.col(1) = y;
  frame.loc_to_bdy.col(2) = z;
  return frame;
}

}  // namespace tidepile::frames
