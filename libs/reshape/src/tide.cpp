#include "tidepile/reshape/tide.hpp"

namespace tidepile::reshape {

PlanetTide::PlanetTide(double gm_m3_s2, double perigee_distance_m, double perigee_speed_m_s)
    : gm_(gm_m3_s2), orbit_(gm_m3_s2, perigee_distance_m, perigee_speed_m_s) {}

Vec3 PlanetTide::planet_position_sim_m(double sim_time_s) const {
  const Vec3 centre_spc = orbit_.state_at(clock_.orbit_time_s(sim_time_s)).position_m;
  return clock_.sim_to_spc.transpose() * Vec3(-centre_spc);
}

void PlanetTide::add_forces(const dem::ForceContext& context, std::span<Vec3> force_N) const {
  if (!armed_) return;
  // Centre of mass and the planet relative to it (serial sums in index order: deterministic).
  double mass = 0;
  Vec3 moment = Vec3::Zero();
  for (const int i : context.moving) {
    const auto k = static_cast<std::size_t>(i);
    mass += context.mass_kg[k], moment += context.mass_kg[k] * context.position_m[k];
  }
  const Vec3 centre = moment / mass;
  const Vec3 planet = planet_position_sim_m(context.time_s);
  // Newton: g_P(r) = GM (P − r)/|P − r|³ at r relative to the centre of mass.
  const auto field = [&](const Vec3& r) {
    const Vec3 d = planet - r;
    const double n = d.norm();
    return Vec3(gm_ * d / (n * n * n));
  };
  Vec3 mean = Vec3::Zero();
  for (const int i : context.moving) {
    const auto k = static_cast<std::size_t>(i);
    mean += context.mass_kg[k] * field(context.position_m[k] - centre);
  }
  mean /= mass;
  for (const int i : context.moving) {
    const auto k = static_cast<std::size_t>(i);
    force_N[k] += context.mass_kg[k] * (field(context.position_m[k] - centre) - mean);
  }
}

}  // namespace tidepile::reshape
