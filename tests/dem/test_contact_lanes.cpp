// The lane copies of the contact (libs/dem/src/contact_lanes.inc) against the scalar model of
// contact_model.hpp, one contact at a time: random touching pairs, with the cases where the
// scalar model branches made frequent (springs zero, −0 or along the normal; no relative spin;
// no tangential dashpot; μ_s = 0; sliders that slip; the initial evaluation), every output and
// history compared bit for bit, for every transcribed model and each copy the CPU runs.
#include <gtest/gtest.h>

#include <cstring>

#include "contact_lanes.hpp"
#include "engine_state.hpp"
#include "tidepile/core/rng.hpp"

#if TIDEPILE_DEM_HAS_LANES
namespace {
using namespace tidepile;
using namespace tidepile::dem;

constexpr double lane_dt_s = 1e-5;

/// One touching pair's inputs, as ContactPassFor::pair hands them to the scalar model.
struct RandomContact {
  Vec3 dx, velocity_half[2], spin_half[2], velocity_pred[2], spin_pred[2], spring_m, rolling_rad;
  double distance2, radius_p, radius_q, reduced_radius, inv_inertia[2], damping_n, damping_t;
  PairMaterial material;
};

Vec3 random_vector(Rng& rng, double scale) {
  return Vec3(rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale));
}

RandomContact random_contact(Rng& rng) {
  RandomContact x;
  x.radius_p = rng.uniform(0.009, 0.0115), x.radius_q = rng.uniform(0.009, 0.0115);
  x.reduced_radius = x.radius_p * x.radius_q / (x.radius_p + x.radius_q);
  const Vec3 n = random_vector(rng, 1).normalized();
  x.dx = (x.radius_p + x.radius_q) * rng.uniform(0.97, 0.99999) * n;
  x.distance2 = x.dx.squaredNorm();
  for (int b = 0; b < 2; ++b) {
    x.velocity_half[b] = random_vector(rng, 0.3), x.spin_half[b] = random_vector(rng, 30);
    x.velocity_pred[b] = x.velocity_half[b] + random_vector(rng, 0.01);
    x.spin_pred[b] = x.spin_half[b] + random_vector(rng, 1);
    x.inv_inertia[b] = rng.uniform(1e5, 1e7);
  }
  const int branch_case = static_cast<int>(rng.next() % 6);
  if (branch_case == 0) {  // no relative motion: zero rolling speed and twist
    x.spin_pred[1] = x.spin_pred[0], x.spin_half[1] = x.spin_half[0], x.velocity_pred[1] = x.velocity_pred[0];
  }
  if (branch_case == 1) x.spin_pred[0] = x.spin_pred[1] = Vec3::Zero();
  x.spring_m = branch_case == 2 ? Vec3::Zero() : branch_case == 3 ? Vec3(-0.0, 0.0, -0.0) : random_vector(rng, 1e-4);
  if (branch_case == 4) x.spring_m = 1e-4 * n;  // projects to (almost) nothing
  x.rolling_rad = branch_case == 2 ? Vec3::Zero() : random_vector(rng, 1e-2);
  x.material.k_n_kg_s2 = 1e6, x.material.k_t_kg_s2 = 3e5;
  x.material.mu_s = rng.next() % 3 != 0 ? rng.uniform(0, 1.5) : 0.0;
  x.material.mu_r = rng.uniform(0, 3), x.material.mu_t = rng.uniform(0, 0.1);
  x.damping_n = rng.uniform(0, 5);
  x.damping_t = rng.next() % 3 != 0 ? rng.uniform(0, 3) : 0.0;
  return x;
}

/// The scalar model on x (its histories updated in place), as ContactPassFor::pair calls it.
template <class Model>
ContactForces scalar_respond(RandomContact& x, double dt_s, double spring_dt_s) {
  ContactGeometry g = sphere_contact_geometry(x.dx, x.distance2, x.radius_p, x.radius_q, x.reduced_radius);
  set_half_step_geometry(g, x.dx - (0.5 * dt_s) * (x.velocity_half[1] - x.velocity_half[0]));
  const SphereKinematics p{x.velocity_half[0], x.spin_half[0], x.velocity_pred[0], x.spin_pred[0], 1.0,
                           x.inv_inertia[0]};
  const SphereKinematics q{x.velocity_half[1], x.spin_half[1], x.velocity_pred[1], x.spin_pred[1], 1.0,
                           x.inv_inertia[1]};
  return Model::respond(g, p, q, x.material, x.damping_n, x.damping_t, dt_s, spring_dt_s, x.spring_m, x.rolling_rad);
}

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), sizeof(Vec3)) == 0; }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }
}  // namespace

#pragma GCC push_options
#pragma GCC target("avx2")
#define LANES avx2
#include "lane_check.inc"
#undef LANES
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,avx512f")
#define LANES avx512
#include "lane_check.inc"
#undef LANES
#pragma GCC pop_options

TEST(ContactLanes, EachLaneEqualsTheScalarModel) {
  constexpr int sets = 4000;  // per model: 16 000 contacts on AVX2, 32 000 on AVX-512
  tidepile::Rng rng(29);
  if (!detail::cpu_supports(tidepile::dem::KernelIsa::avx2)) GTEST_SKIP() << "this CPU has no AVX2";
  EXPECT_EQ(avx2::all_models(sets, rng), 0);
  if (!detail::cpu_supports(tidepile::dem::KernelIsa::avx512)) GTEST_SKIP() << "this CPU has no AVX-512";
  EXPECT_EQ(avx512::all_models(sets, rng), 0);
}
#endif
