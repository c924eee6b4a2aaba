#pragma once
// Four sphere–sphere contacts at once on AVX2 lanes: the frictional contact of contact_model.hpp
// (tangential spring, rolling and twisting parts) transcribed operation for operation, so each
// lane rounds exactly as the scalar model does (test Determinism.AvxAndBaselineKernelsBitIdentical).
// The scalar model stays the reference and the home of the equations and their sources; this file
// only changes how many contacts one instruction stream carries. Why: a contact is a chain of
// dependent square roots and divisions (≈ 110 cycles of latency) that out-of-order execution
// cannot overlap with the next contact's, so one contact per chain leaves the core idle
// (docs/BENCHMARKS.md, "Four contacts per instruction").
// Branches of the scalar model become selects: both sides are computed, the taken one is kept
// bit for bit (an untaken side may hold inf or NaN, never read).
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#include <type_traits>

#include "engine_state.hpp"

#define TIDEPILE_DEM_HAS_LANES 1

#pragma GCC push_options
#pragma GCC target("avx2")

namespace tidepile::dem::detail::lanes {

inline constexpr int width = 4;
using D4 = double __attribute__((vector_size(32)));
using M4 = long long __attribute__((vector_size(32)));  ///< a comparison's lanes: all ones or zero

/// Lane code is inlined into the AVX2 pass; code outside this region that uses it needs the target too.
#define TIDEPILE_LANE [[gnu::always_inline, gnu::target("avx2")]] inline

TIDEPILE_LANE D4 splat(double v) { return D4{v, v, v, v}; }
TIDEPILE_LANE D4 sqrt(D4 v) { return _mm256_sqrt_pd(v); }
TIDEPILE_LANE D4 abs(D4 v) { return _mm256_andnot_pd(splat(-0.0), v); }  // clears the sign, as fabs
TIDEPILE_LANE D4 select(M4 take_a, D4 a, D4 b) { return take_a ? a : b; }

/// A 3-vector of four lanes; the operations are Eigen's on Vec3, in its order of evaluation
/// (dot and squared norm sum left to right: (x + y) + z).
struct V3 {
  D4 x, y, z;
};
TIDEPILE_LANE V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
TIDEPILE_LANE V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
TIDEPILE_LANE V3 operator-(const V3& a) { return {-a.x, -a.y, -a.z}; }
TIDEPILE_LANE V3 operator*(D4 s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
TIDEPILE_LANE V3 operator*(double s, const V3& a) { return splat(s) * a; }
TIDEPILE_LANE V3 operator/(const V3& a, D4 s) { return {a.x / s, a.y / s, a.z / s}; }
TIDEPILE_LANE D4 dot(const V3& a, const V3& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
TIDEPILE_LANE D4 squared_norm(const V3& a) { return dot(a, a); }
TIDEPILE_LANE V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
TIDEPILE_LANE V3 select(M4 take_a, const V3& a, const V3& b) {
  return {select(take_a, a.x, b.x), select(take_a, a.y, b.y), select(take_a, a.z, b.z)};
}
TIDEPILE_LANE V3 zero3() { return {splat(0.0), splat(0.0), splat(0.0)}; }

/// Lane l of each output is element index[l] of the input.
TIDEPILE_LANE D4 gather(const double* values, const std::size_t* index) {
  return D4{values[index[0]], values[index[1]], values[index[2]], values[index[3]]};
}
TIDEPILE_LANE V3 gather(const Vec3* values, const std::size_t* index) {
  const Vec3 &a = values[index[0]], &b = values[index[1]], &c = values[index[2]], &d = values[index[3]];
  return {D4{a.x(), b.x(), c.x(), d.x()}, D4{a.y(), b.y(), c.y(), d.y()}, D4{a.z(), b.z(), c.z(), d.z()}};
}
TIDEPILE_LANE Vec3 lane(const V3& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }

/// One body's side of four contacts (SphereKinematics on lanes).
struct Body {
  V3 velocity_half, spin_half, velocity_pred, spin_pred;
  D4 inv_inertia;
};

/// Four contacts' inputs: what ContactPassFor::pair hands the scalar model.
struct Contacts {
  V3 dx;
  D4 distance2, radius_p, radius_q, reduced_radius;
  D4 k_n, k_t, mu_s, mu_r, mu_t, damping_n, damping_t;
  Body p, q;
  V3 spring_m, rolling_rad;
};

/// ContactForces on lanes.
struct Forces {
  V3 force_p, torque_p, torque_q, friction_torque_p;
  D4 dissipated;
  TIDEPILE_LANE Forces()
      : force_p(zero3()), torque_p(zero3()), torque_q(zero3()), friction_torque_p(zero3()), dissipated(splat(0.0)) {}
};

/// sphere_contact_geometry and set_half_step_geometry.
struct Geometry {
  V3 normal, normal_half;
  D4 overlap, lever_p, lever_q, lever_p_half, lever_q_half;
};
TIDEPILE_LANE Geometry geometry(const Contacts& c, double dt_s) {
  Geometry g;
  const D4 distance = sqrt(c.distance2);
  const D4 inv_distance = 1.0 / distance;
  g.normal = inv_distance * c.dx;
  g.overlap = c.radius_p + c.radius_q - distance;
  g.lever_p = (c.radius_p * c.radius_p - c.radius_q * c.radius_q + c.distance2) * (0.5 * inv_distance);
  g.lever_q = distance - g.lever_p;
  const V3 dx_half = c.dx - splat(0.5 * dt_s) * (c.q.velocity_half - c.p.velocity_half);
  const D4 distance_half = sqrt(squared_norm(dx_half));
  g.normal_half = dx_half / distance_half;
  const D4 scale = distance_half / (g.lever_p + g.lever_q);
  g.lever_p_half = g.lever_p * scale;
  g.lever_q_half = g.lever_q * scale;
  return g;
}

/// keep_in_tangent_plane.
TIDEPILE_LANE void keep_in_tangent_plane(V3& history, const V3& n) {
  const D4 length2 = squared_norm(history);
  const V3 projected = history - dot(history, n) * n;
  const D4 projected2 = squared_norm(projected);
  const V3 kept = select(projected2 > 0.0, sqrt(length2 / projected2) * projected, zero3());
  history = select(length2 == 0.0, history, kept);
}

/// The slider of a spring–dashpot (TangentialSpring, RollingSpringDashpotSliderOf): where
/// |F|² > limit², F is scaled to the limit; returns those lanes (their spring is then reset).
TIDEPILE_LANE M4 scale_to_limit(V3& force, D4 limit) {
  const D4 force2 = squared_norm(force);
  const M4 over = force2 > limit * limit;
  force = select(over, (limit / sqrt(force2)) * force, force);
  return over;
}

/// TangentialSpring::apply.
TIDEPILE_LANE void tangential(const Contacts& c, const Geometry& g, D4 normal_force, const V3& u_t_half,
                              const V3& u_t_pred, double dt_s, double spring_dt_s, V3& spring, Forces& out) {
  const V3& n = g.normal;
  keep_in_tangent_plane(spring, n);
  const D4 before2 = squared_norm(spring);
  spring = spring + spring_dt_s * u_t_half;
  V3 force = c.k_t * spring + c.damping_t * u_t_pred;
  const M4 slipping = scale_to_limit(force, c.mu_s * normal_force);
  const V3 reset = (force - c.damping_t * u_t_pred) / c.k_t;
  const D4 loss = c.k_t * dot(reset, u_t_half) * spring_dt_s - 0.5 * c.k_t * (squared_norm(reset) - before2);
  spring = select(slipping, reset, spring);
  out.force_p = out.force_p + force;
  const V3 arm = cross(n, force);
  out.torque_p = out.torque_p + g.lever_p * arm;
  out.torque_q = out.torque_q + g.lever_q * arm;
  out.dissipated = out.dissipated + (c.damping_t * squared_norm(u_t_pred) * dt_s + select(slipping, loss, splat(0.0)));
}

/// A constant-torque friction magnitude capped so that it at most removes one_step_cap_fraction of
/// `rate` within a step (RollingConstantTorque, TwistingConstantTorque).
TIDEPILE_LANE D4 capped(D4 magnitude, D4 response, D4 rate) {
  const D4 cap = one_step_cap_fraction * rate;
  return select(magnitude * response > cap, cap / response, magnitude);
}

/// Adds a friction torque where `acts`; elsewhere the sums stay as they are (the scalar model's
/// early return), not even + 0, which would turn a −0 into +0.
TIDEPILE_LANE void add_friction_torque(M4 acts, const V3& torque, Forces& out) {
  out.torque_p = select(acts, out.torque_p + torque, out.torque_p);
  out.torque_q = select(acts, out.torque_q - torque, out.torque_q);
  out.friction_torque_p = select(acts, out.friction_torque_p + torque, out.friction_torque_p);
}

/// RollingConstantTorque::apply.
TIDEPILE_LANE void rolling_constant_torque(const Contacts& c, const Geometry& g, D4 normal_force, double dt_s,
                                           Forces& out) {
  const V3 v_rot = cross(g.lever_p * c.p.spin_pred - g.lever_q * c.q.spin_pred, g.normal);
  const D4 speed = sqrt(squared_norm(v_rot));
  const D4 response = (g.lever_p * c.p.inv_inertia + g.lever_q * c.q.inv_inertia) * dt_s;
  const D4 magnitude = capped(c.mu_r * c.reduced_radius * normal_force, response, speed);
  add_friction_torque(speed != 0.0, (magnitude / speed) * cross(v_rot, g.normal), out);
}

/// RollingSpringDashpotSliderOf<Arms>::apply.
template <class Rolling>
TIDEPILE_LANE void rolling_spring_dashpot_slider(const Contacts& c, const Geometry& g, D4 normal_force, double dt_s,
                                                 double spring_dt_s, V3& theta, Forces& out) {
  const V3& n = g.normal;
  const D4 arm2 = Rolling::beta * Rolling::beta * c.reduced_radius * c.reduced_radius;
  const D4 k_r = c.k_n * arm2, c_r = c.damping_n * arm2;
  keep_in_tangent_plane(theta, n);
  const D4 before2 = squared_norm(theta);
  const V3 w_half_all = c.p.spin_half - c.q.spin_half;
  const V3 w_half = w_half_all - dot(w_half_all, n) * n;
  theta = theta + spring_dt_s * w_half;
  const V3 w_pred_all = c.p.spin_pred - c.q.spin_pred;
  const V3 w_pred = w_pred_all - dot(w_pred_all, n) * n;
  V3 torque = (-k_r) * theta - c_r * w_pred;
  const M4 slipping = scale_to_limit(torque, c.mu_r * Rolling::limit_beta * c.reduced_radius * normal_force);
  const V3 reset = -(torque + c_r * w_pred) / k_r;
  const D4 loss = k_r * dot(reset, w_half) * spring_dt_s - 0.5 * k_r * (squared_norm(reset) - before2);
  theta = select(slipping, reset, theta);
  out.torque_p = out.torque_p + torque;
  out.torque_q = out.torque_q - torque;
  out.dissipated = out.dissipated + (c_r * squared_norm(w_pred) * dt_s + select(slipping, loss, splat(0.0)));
}

/// TwistingConstantTorque::apply.
TIDEPILE_LANE void twisting_constant_torque(const Contacts& c, const Geometry& g, D4 normal_force, double dt_s,
                                            Forces& out) {
  const D4 twist = dot(c.p.spin_pred - c.q.spin_pred, g.normal);
  const D4 radius2 = c.radius_p * c.radius_p - g.lever_p * g.lever_p;
  const D4 contact_radius2 = select(0.0 < radius2, radius2, splat(0.0));  // std::max(0.0, radius2)
  const D4 response = (c.p.inv_inertia + c.q.inv_inertia) * dt_s;
  const D4 magnitude = capped(c.mu_t * sqrt(contact_radius2) * normal_force, response, abs(twist));
  add_friction_torque(twist != 0.0, select(twist > 0.0, -magnitude, magnitude) * g.normal, out);
}

/// The scalar model's parts that this file transcribes: the tangential spring, any rolling part,
/// and either twisting part. Other models run the scalar rows.
template <class Model>
inline constexpr bool transcribed = std::is_same_v<typename Model::tangential, TangentialSpring> &&
                                    (std::is_same_v<typename Model::rolling, NoRolling> ||
                                     std::is_same_v<typename Model::rolling, RollingConstantTorque> ||
                                     std::is_same_v<typename Model::rolling, RollingSpringDashpotSlider> ||
                                     std::is_same_v<typename Model::rolling, RollingHeldConstantTorque>);

/// ContactModel<TangentialSpring, Rolling, Twisting>::respond for four touching, frictional pairs.
template <class Model>
TIDEPILE_LANE Forces respond(Contacts& c, double dt_s, double spring_dt_s) {
  const Geometry g = geometry(c, dt_s);
  const V3& n = g.normal;
  Forces out;
  const V3 dv_pred = c.q.velocity_pred - c.p.velocity_pred;
  const D4 u_n_pred = dot(dv_pred, n);
  const D4 normal_N = -c.k_n * g.overlap + c.damping_n * u_n_pred;
  out.force_p = normal_N * n;
  out.dissipated = c.damping_n * u_n_pred * u_n_pred * dt_s;
  const D4 normal_force = abs(normal_N);
  const V3 u_half = c.q.velocity_half - c.p.velocity_half +
                    cross(g.normal_half, g.lever_q_half * c.q.spin_half + g.lever_p_half * c.p.spin_half);
  const V3 u_t_half = u_half - dot(u_half, n) * n;
  const V3 u_pred = dv_pred + cross(n, g.lever_q * c.q.spin_pred + g.lever_p * c.p.spin_pred);
  const V3 u_t_pred = select(c.damping_t != 0.0, u_pred - u_n_pred * n, zero3());
  tangential(c, g, normal_force, u_t_half, u_t_pred, dt_s, spring_dt_s, c.spring_m, out);
  using Rolling = typename Model::rolling;
  if constexpr (std::is_same_v<Rolling, RollingConstantTorque>) {
    rolling_constant_torque(c, g, normal_force, dt_s, out);
  } else if constexpr (Model::has_rolling_history) {
    rolling_spring_dashpot_slider<Rolling>(c, g, normal_force, dt_s, spring_dt_s, c.rolling_rad, out);
  }
  if constexpr (Model::twisting::active) twisting_constant_torque(c, g, normal_force, dt_s, out);
  return out;
}

}  // namespace tidepile::dem::detail::lanes

#pragma GCC pop_options
#endif
