// Binary collisions against the closed forms of the linear spring–dashpot (SRM12 eq. 15, 36–38),
// and walls against a sphere of infinite mass.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "dem_scenes.hpp"
#include "tidepile/dem/analytic_cases.hpp"

using namespace tidepile;
using namespace tidepile::dem;
using namespace tidepile::dem::test;

namespace {

using CollisionResult = CollisionMeasure;

constexpr double approach_m_s = 0.05;
constexpr double initial_gap_m = 1e-4;

CollisionResult head_on(const Material& m, double dt_per_tc) {
  const double t_c = contact_duration_s(m.k_n_kg_s2, sphere_mass_kg() / 2, m.eps_n);
  return head_on_collision(m, radius_m, density_kg_m3, approach_m_s, t_c / dt_per_tc);
}

}  // namespace

TEST(Collision, HeadOnRestitutionAndDuration) {
  for (double eps : {0.1, 0.55, 0.95, 1.0}) {
    const Material m = custom_material(0, 0, 0, eps, 1, 83.3, 23.8);
    const CollisionResult r = head_on(m, 500);
    const double t_c = contact_duration_s(m.k_n_kg_s2, sphere_mass_kg() / 2, eps);
    EXPECT_NEAR(r.restitution / eps, 1.0, 0.005) << "eps_n = " << eps;
    EXPECT_NEAR(r.duration_s / t_c, 1.0, 0.01) << "eps_n = " << eps;
  }
}

// The restitution of a damped collision converges at second order in dt (the dashpot uses the
// velocities predicted to the force time): error ratios ≈ 4 per halving (issue 11: within ±0.2).
TEST(Collision, RestitutionErrorIsSecondOrderInDt) {
  const Material m = custom_material(0, 0, 0, 0.55, 1, 83.3, 23.8);
  const auto error = [&](double per_contact) { return std::abs(head_on(m, per_contact).restitution / 0.55 - 1); };
  const double e20 = error(20), e40 = error(40), e80 = error(80);
  EXPECT_NEAR(std::log2(e20 / e40), 2.0, 0.2) << e20 << " " << e40 << " " << e80;
  EXPECT_NEAR(std::log2(e40 / e80), 2.0, 0.2) << e20 << " " << e40 << " " << e80;
}

namespace {

/// A sphere approaching a surface point `contact` along −`inward` (the unit normal pointing into
/// the free side), with the wall (or a fixed sphere) added by `add_obstacle`.
CollisionResult against_obstacle(const Material& m, const Vec3& contact, const Vec3& inward,
                                 const std::function<void(Simulation&)>& add_obstacle, Particles extra = {}) {
  const double mass = sphere_mass_kg();
  const double t_c = contact_duration_s(m.k_n_kg_s2, mass, m.eps_n);
  Particles p = std::move(extra);
  const Vec3 centre = contact + (radius_m + initial_gap_m) * inward;
  const std::size_t i = p.add(1, centre, radius_m, mass, 0, false);
  p.velocity_m_s[i] = -approach_m_s * inward;
  Simulation sim(std::move(p), {m}, open_config(t_c / 500));
  add_obstacle(sim);
  return measure_collision(
      sim, [&](const Particles& q) { return (q.position_m[i] - contact).dot(inward) - radius_m; },
      [&](const Particles& q) { return q.velocity_m_s[i].dot(inward); }, approach_m_s);
}

}  // namespace

TEST(Collision, EveryWallTypeActsAsASphereOfInfiniteMass) {
  const Material m = custom_material(0, 0, 0, 0.55, 1, 83.3, 23.8);
  // reference: a fixed sphere (infinite mass) of the same radius, touched at the origin from +z
  Particles fixed;
  fixed.add(100, Vec3(0, 0, -radius_m), radius_m, sphere_mass_kg(), 0, true);
  const CollisionResult sphere = against_obstacle(
      m, Vec3::Zero(), Vec3::UnitZ(), [](Simulation&) {}, fixed);
  EXPECT_NEAR(sphere.restitution / m.eps_n, 1.0, 0.005);
  const double s = std::sqrt(0.5);
  const std::vector<std::tuple<std::string, Vec3, Vec3, std::function<void(Simulation&)>>> walls = {
      {"plane", Vec3::Zero(), Vec3::UnitZ(),
       [](Simulation& w) {
         w.add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
       }},
      {"disk", Vec3(0.01, 0.02, 0), Vec3::UnitZ(),
       [](Simulation& w) {
         w.add_wall(DiskWall{Vec3::Zero(), Vec3::UnitZ(), 0.05, 0});
       }},
      {"cylinder (inside)", Vec3(0.1, 0, 0), -Vec3::UnitX(),
       [](Simulation& w) {
         w.add_wall(CylinderWall{Vec3(0, 0, -0.1), Vec3::UnitZ(), 0.1, 0.2, 0});
       }},
      {"cone (inside the funnel)", Vec3(0.1, 0, 0.05), Vec3(-s, 0, s),
       [](Simulation& w) {
         w.add_wall(ConeWall{Vec3::Zero(), Vec3::UnitZ(), 0.05, 0.15, 0.1, 0});
       }},
  };
  for (const auto& [name, contact, inward, add] : walls) {
    const CollisionResult r = against_obstacle(m, contact, inward, add);
    EXPECT_NEAR(r.restitution / sphere.restitution, 1.0, 1e-3) << name;
    EXPECT_NEAR(r.duration_s / sphere.duration_s, 1.0, 1e-3) << name;
  }
}

TEST(Collision, WallsByName) {
  WallSet set;
  add_wall_by_name(set, "plane", {0, 0, 0, 0, 0, 2}, 0);
  add_wall_by_name(set, "cone", {0, 0, 0, 0, 0, 1, 0.05, 0.15, 0.1}, 0);
  EXPECT_EQ(set.size(), 2u);
  EXPECT_DOUBLE_EQ(std::get<0>(set.walls)[0].normal.z(), 1.0);
  EXPECT_THROW(add_wall_by_name(set, "torus", {}, 0), InputError);
  EXPECT_THROW(add_wall_by_name(set, "disk", {0, 0, 0}, 0), InputError);
}
