#pragma once
// The soft-sphere contact model of SPEC §4 (Schwartz, Richardson & Michel 2012, Granular Matter
// 14:363, "SRM12" below), split into parts: the normal spring–dashpot (always present) and
// compile-time policies for the tangential spring, rolling and twisting friction. A driver
// instantiates ContactModel<Tangential, Rolling, Twisting> with the parts a scene needs, so a
// frictionless scene compiles to the normal part alone. Every function here is pure and works
// on two spheres (or a sphere and a wall), so each part is unit-testable without a scene.
#include <algorithm>
#include <cmath>
#include <string>

#include "tidepile/core/vec.hpp"
#include "tidepile/dem/material.hpp"

/// The kernel's pieces are small and called once per contact: inline them into the pass.
#define TIDEPILE_DEM_KERNEL [[gnu::always_inline]] inline

namespace tidepile::dem {

/// Model parameters of one contact (a material pair); damping factors are C/sqrt(μ) so the
/// per-pair dashpot is factor·sqrt(reduced mass).
struct PairMaterial {
  double k_n_kg_s2 = 0;
  double k_t_kg_s2 = 0;
  double mu_s = 0;
  double mu_r = 0;
  double mu_t = 0;
  double damping_n_per_sqrt_kg = 0;  ///< C_n / sqrt(μ), SRM12 eq. 15
  double damping_t_per_sqrt_kg = 0;  ///< C_t / sqrt(μ), SRM12 eq. 15 with k_t, ε_t
  /// No friction part acts (μ_s = μ_r = μ_t = 0): the normal spring–dashpot is the whole contact.
  [[nodiscard]] bool frictionless() const { return mu_s == 0 && mu_r == 0 && mu_t == 0; }
};

/// Parameters of a contact between materials a and b: the mean of each parameter (a = b gives
/// the material itself). Documented in docs/physics.md.
PairMaterial mix_materials(const Material& a, const Material& b);

/// Geometry of one contact; n points from p to q (for a wall, q is the wall).
struct ContactGeometry {
  Vec3 normal;
  double overlap_m = 0;
  double lever_p_m = 0;  ///< centre of p to the contact point
  double lever_q_m = 0;  ///< centre of q to the contact point (0 for a wall)
  double reduced_radius_m = 0;
  double radius_p_m = 0;
  /// Normal and lever arms at the middle of the step, t_{n+1/2}, where the drift's velocities
  /// belong: the tangential spring advances by the contact-point velocity taken there. (With the
  /// end-of-step geometry instead, a pair turning rigidly at ω slips by (dt/2) ω×(ω×d) each step, a
  /// spurious creep proportional to dt: docs/physics.md.) The end-of-step values for walls.
  Vec3 normal_half;
  double lever_p_half_m = 0;
  double lever_q_half_m = 0;
};

/// Velocities of one body: at the half step (what the drift used) and predicted to the force
/// evaluation time t_{n+1} (v_{n+1/2} + a_n dt/2), plus inverse mass and inertia (0: fixed or wall).
/// inv_inertia is what the constant-torque caps may spend: 1/I times the grain's contact count.
struct SphereKinematics {
  const Vec3& velocity_half;  // references into the engine's arrays: nothing is copied per contact
  const Vec3& spin_half;
  const Vec3& velocity_pred;
  const Vec3& spin_pred;
  double inv_mass = 0;
  double inv_inertia = 0;
};

/// A wall or any body at rest with infinite mass.
inline const Vec3 zero_vector = Vec3::Zero();
inline const SphereKinematics immovable{zero_vector, zero_vector, zero_vector, zero_vector, 0.0, 0.0};

/// What a contact does in one step: force on p (q gets minus it), torques on p and q, the
/// energy it dissipated (J) by damping and sliding during the step, and the rolling + twisting
/// torque on p (q gets minus it). Those torques have no potential: the integrator books the work
/// they do in its kicks as dissipated, exactly as it applies them (docs/physics.md).
struct ContactForces {
  Vec3 force_p_N;
  Vec3 torque_p_Nm;
  Vec3 torque_q_Nm;
  Vec3 friction_torque_p_Nm;
  double dissipated_J;
  // always inlined, also into the pass's AVX2 copy (contact_pass.cpp), which GCC does not inline
  // ordinary functions of the default target into
  TIDEPILE_DEM_KERNEL ContactForces()
      : force_p_N(Vec3::Zero()),
        torque_p_Nm(Vec3::Zero()),
        torque_q_Nm(Vec3::Zero()),
        friction_torque_p_Nm(Vec3::Zero()),
        dissipated_J(0) {}
};

/// Sphere–sphere geometry for centres dx = x_q − x_p apart, |dx|² = distance2 < (s_p + s_q)² (SPEC §4).
TIDEPILE_DEM_KERNEL ContactGeometry sphere_contact_geometry(const Vec3& dx, double distance2, double radius_p,
                                                            double radius_q, double reduced_radius) {
  ContactGeometry g;
  const double distance = std::sqrt(distance2);
  const double inv_distance = 1.0 / distance;
  g.normal = dx * inv_distance;
  g.overlap_m = radius_p + radius_q - distance;
  // SRM12 §2: lever arm to the centre of the intersection circle
  g.lever_p_m = (radius_p * radius_p - radius_q * radius_q + distance2) * (0.5 * inv_distance);
  g.lever_q_m = distance - g.lever_p_m;
  g.reduced_radius_m = reduced_radius;  // s_p s_q / (s_p + s_q), precomputed per pair
  g.radius_p_m = radius_p;
  g.normal_half = g.normal;
  g.lever_p_half_m = g.lever_p_m;
  g.lever_q_half_m = g.lever_q_m;
  return g;
}

/// Sets the half-step normal and levers of a sphere pair from its separation at t_{n+1/2},
/// dx_half = dx − (dt/2)(v_q − v_p)_{n+1/2} (the midpoint of the drift); the levers keep their ratio.
TIDEPILE_DEM_KERNEL void set_half_step_geometry(ContactGeometry& g, const Vec3& dx_half) {
  const double distance_half = dx_half.norm();
  g.normal_half = dx_half / distance_half;
  const double scale = distance_half / (g.lever_p_m + g.lever_q_m);
  g.lever_p_half_m = g.lever_p_m * scale;
  g.lever_q_half_m = g.lever_q_m * scale;
}

/// Sphere–wall geometry: the wall is a sphere of infinite radius touching at `surface_point`
/// (l_p → distance, l_q → 0, R* → s_p), distance2 = |surface_point − x_p|² < s_p².
TIDEPILE_DEM_KERNEL ContactGeometry wall_contact_geometry(const Vec3& dx, double distance2, double radius_p) {
  ContactGeometry g;
  const double distance = std::sqrt(distance2);
  g.normal = dx / distance;
  g.overlap_m = radius_p - distance;
  g.lever_p_m = distance;
  g.lever_q_m = 0;
  g.reduced_radius_m = radius_p;
  g.radius_p_m = radius_p;
  g.normal_half = g.normal;  // a wall's contact point is not a material point: no midpoint geometry
  g.lever_p_half_m = g.lever_p_m;
  g.lever_q_half_m = 0;
  return g;
}

/// Relative velocity of q's contact point with respect to p's: u = v_q − v_p + l_q n×ω_q + l_p n×ω_p.
/// (Derived from v + ω × (lever vector); SPEC §4 prints "− l_p n×ω_p", see docs/physics.md.)
TIDEPILE_DEM_KERNEL Vec3 contact_velocity(const Vec3& n, double lever_p, double lever_q, const Vec3& v_p,
                                          const Vec3& w_p, const Vec3& v_q, const Vec3& w_q) {
  return v_q - v_p + n.cross(lever_q * w_q + lever_p * w_p);
}

/// Everything a friction part needs besides geometry.
struct FrictionInputs {
  const ContactGeometry& geometry;
  const SphereKinematics& p;
  const SphereKinematics& q;
  const PairMaterial& material;
  double normal_force_N;  ///< |F_N|, including the damping part
  double dt_s;
  double spring_dt_s;  ///< dt, or 0 for the initial evaluation (no drift happened)
  double damping_n;    ///< C_n of this pair (the rolling dashpot of the SDS model scales it)
};

/// Projects a history vector onto the tangent plane of n keeping its length (the LAMMPS choice).
TIDEPILE_DEM_KERNEL void keep_in_tangent_plane(Vec3& history, const Vec3& n) {
  const double length2 = history.squaredNorm();
  if (length2 == 0) return;
  const Vec3 projected = history - history.dot(n) * n;
  const double projected2 = projected.squaredNorm();
  history = projected2 > 0 ? Vec3(projected * std::sqrt(length2 / projected2)) : Vec3::Zero();
}

// ---- tangential part ----

/// μ_s = 0: no tangential force, no history.
struct NoTangential {
  static constexpr bool active = false;
  static constexpr bool turning = false;
  static constexpr const char* name = "none";
  static void apply(const FrictionInputs&, const Vec3&, const Vec3&, double, Vec3&, ContactForces&) {}
};

/// Turns a tangent-plane history about the normal n by the angle φ (first order, the length kept):
/// the pair's own turn about n within a step, which the projection onto the new tangent plane
/// cannot see. Without it the spring of a pair that turns about its normal stays fixed in space.
TIDEPILE_DEM_KERNEL void turn_about_normal(Vec3& history, const Vec3& n, double phi_rad) {
  const double length2 = history.squaredNorm();
  const Vec3 turned = history + phi_rad * n.cross(history);
  const double turned2 = turned.squaredNorm();
  if (turned2 > 0) history = turned * std::sqrt(length2 / turned2);
}

/// Linear tangential spring with history S (SRM12 eq. 17–19). Each step S is projected onto the new
/// tangent plane keeping its length (the LAMMPS choice), then advanced by u_t(t_{n+1/2}) dt, the
/// contact-point displacement of the drift (consistent half step). F_T = k_t S + C_t u_t(t_{n+1}).
/// Coulomb limit |F_T| ≤ μ_s |F_N|: when exceeded F_T is scaled to the limit and S reset to
/// (F_T − C_t u_t)/k_t (Luding 2008 rescale).
/// `Turning`: S also turns with the pair about the normal, by the mean spin ½(ω_p + ω_q)·n dt at the
/// half step, so a pair in rigid rotation keeps its spring where it is on the grains (frame
/// indifference). Without it a spinning, self-gravitating pile's springs turn against the pile once
/// per rotation and keep it moving (docs/reshape.md); a pile at rest on a surface barely spins.
template <bool Turning>
struct TangentialSpringOf {
  static constexpr bool active = true;
  static constexpr bool turning = Turning;
  static constexpr const char* name = Turning ? "spring_turning" : "spring";
  TIDEPILE_DEM_KERNEL static void apply(const FrictionInputs& in, const Vec3& u_t_half, const Vec3& u_t_pred,
                                        double damping_t, Vec3& spring_m, ContactForces& out) {
    const Vec3& n = in.geometry.normal;
    keep_in_tangent_plane(spring_m, n);
    if constexpr (Turning)
      turn_about_normal(spring_m, n, 0.5 * (in.p.spin_half + in.q.spin_half).dot(n) * in.spring_dt_s);
    const double k_t = in.material.k_t_kg_s2;
    const double before2 = spring_m.squaredNorm();
    spring_m += u_t_half * in.spring_dt_s;
    Vec3 force = k_t * spring_m + damping_t * u_t_pred;
    double friction_loss_J = 0;
    const double limit_N = in.material.mu_s * in.normal_force_N;
    const double force2 = force.squaredNorm();
    if (force2 > limit_N * limit_N) {
      force *= limit_N / std::sqrt(force2);
      spring_m = (force - damping_t * u_t_pred) / k_t;
      // slider loss: the work the applied spring force takes from the grains, k_t S·u dt, less
      // what the spring kept (docs/physics.md); not ½k_t(|S_trial|² − |S|²), which books the
      // trial spring's work and so a phantom ½k_t|u dt|² per step (all of it when μ_s|F_N| = 0)
      friction_loss_J = k_t * spring_m.dot(u_t_half) * in.spring_dt_s - 0.5 * k_t * (spring_m.squaredNorm() - before2);
    }
    out.force_p_N += force;
    // force on p acts at x_p + l_p n, −force on q at x_q − l_q n
    const Vec3 arm = n.cross(force);
    out.torque_p_Nm += in.geometry.lever_p_m * arm;
    out.torque_q_Nm += in.geometry.lever_q_m * arm;
    out.dissipated_J += damping_t * u_t_pred.squaredNorm() * in.dt_s + friction_loss_J;
  }
};
using TangentialSpring = TangentialSpringOf<false>;
using TurningTangentialSpring = TangentialSpringOf<true>;

// ---- rolling part ----

struct NoRolling {
  static constexpr bool active = false;
  static constexpr bool dissipative_torque = false;
  static constexpr const char* name = "none";
  static void apply(const FrictionInputs&, Vec3&, ContactForces&) {}
};

/// SRM12 eq. 20: torque of constant magnitude μ_r R* |F_N| opposing v_rot = l_p ω_p×n − l_q ω_q×n,
/// capped so that within one step it at most stops v_rot (cannot reverse it); a grain with k
/// contacts gives each cap 1/k of its inertia's budget (EngineState::kinematics).
/// The constant-torque friction torques are capped so that they remove at most this fraction of
/// the relative rolling (twisting) rate per step. With the rate predicted to the force time and
/// the torque applied in two half-kicks, a cap of 1 (stop it within one step) leaves the residual
/// motion with an eigenvalue −1 — a period-2 oscillation that never decays and that the damping
/// then dissipates for ever (energy injected); 2/3 gives both eigenvalues ±1/√3, the fastest decay
/// (docs/physics.md).
inline constexpr double one_step_cap_fraction = 2.0 / 3.0;

struct RollingConstantTorque {
  static constexpr bool active = true;
  static constexpr bool dissipative_torque = true;  ///< no potential: the integrator books its work
  static constexpr const char* name = "srm12";
  TIDEPILE_DEM_KERNEL static void apply(const FrictionInputs& in, Vec3& /*history*/, ContactForces& out) {
    const ContactGeometry& g = in.geometry;
    const Vec3 v_rot = (g.lever_p_m * in.p.spin_pred - g.lever_q_m * in.q.spin_pred).cross(g.normal);
    const double speed = v_rot.norm();
    if (speed == 0) return;
    // d|v_rot|/dt per unit torque magnitude: l_p/I_p + l_q/I_q
    const double response = (g.lever_p_m * in.p.inv_inertia + g.lever_q_m * in.q.inv_inertia) * in.dt_s;
    double magnitude = in.material.mu_r * g.reduced_radius_m * in.normal_force_N;
    if (magnitude * response > one_step_cap_fraction * speed) magnitude = one_step_cap_fraction * speed / response;
    const Vec3 torque = (magnitude / speed) * v_rot.cross(g.normal);  // M ê×n on p, −M ê×n on q
    out.torque_p_Nm += torque;
    out.torque_q_Nm -= torque;
    out.friction_torque_p_Nm += torque;
  }
};

/// Spring–dashpot–slider rolling resistance (Jiang et al. 2015, Zhang et al. 2017; SPEC §4):
/// θ accumulates the tangential part of (ω_p − ω_q)(t_{n+1/2}) dt (kept in the tangent plane like
/// S); M_p = −k_r θ − C_r ω_r(t_{n+1}) with k_r = k_n (βR*)², C_r = C_n (βR*)², |M| ≤ μ_r β_lim R* |F_N|
/// (θ rescaled at the limit); M_q = −M_p. β = 0.5. Holds a grain below the threshold exactly.
/// Arms gives β (stiffness and dashpot) and β_lim (the limit) and the name. `Turning`: θ turns with
/// the pair about the normal, as TangentialSpringOf<true>'s S (the two are chosen together).
template <class Arms, bool Turning = false>
struct RollingSpringDashpotSliderOf {
  static constexpr bool active = true;
  static constexpr bool turning = Turning;
  static constexpr bool dissipative_torque = false;  ///< has a potential ½ k_r |θ|²: booked like S
  static constexpr const char* name = Arms::name;
  static constexpr double beta = Arms::beta;
  static constexpr double limit_beta = Arms::limit_beta;
  TIDEPILE_DEM_KERNEL static void apply(const FrictionInputs& in, Vec3& theta_rad, ContactForces& out) {
    const Vec3& n = in.geometry.normal;
    const double arm2 = beta * beta * in.geometry.reduced_radius_m * in.geometry.reduced_radius_m;
    const double k_r = in.material.k_n_kg_s2 * arm2, c_r = in.damping_n * arm2;
    keep_in_tangent_plane(theta_rad, n);
    if constexpr (Turning)
      turn_about_normal(theta_rad, n, 0.5 * (in.p.spin_half + in.q.spin_half).dot(n) * in.spring_dt_s);
    const double before2 = theta_rad.squaredNorm();
    const Vec3 w_half_all = in.p.spin_half - in.q.spin_half;
    const Vec3 w_half = w_half_all - w_half_all.dot(n) * n;
    theta_rad += w_half * in.spring_dt_s;
    const Vec3 w_pred_all = in.p.spin_pred - in.q.spin_pred;
    const Vec3 w_pred = w_pred_all - w_pred_all.dot(n) * n;
    Vec3 torque = -k_r * theta_rad - c_r * w_pred;
    const double limit = in.material.mu_r * limit_beta * in.geometry.reduced_radius_m * in.normal_force_N;
    const double torque2 = torque.squaredNorm();
    double slider_loss_J = 0;
    if (torque2 > limit * limit) {
      torque *= limit / std::sqrt(torque2);
      theta_rad = -(torque + c_r * w_pred) / k_r;
      // as the tangential slider: the spring torque's work on the relative rolling, less what it kept
      slider_loss_J = k_r * theta_rad.dot(w_half) * in.spring_dt_s - 0.5 * k_r * (theta_rad.squaredNorm() - before2);
    }
    out.torque_p_Nm += torque;
    out.torque_q_Nm -= torque;
    out.dissipated_J += c_r * w_pred.squaredNorm() * in.dt_s + slider_loss_J;
  }
  /// Rolling spring constant k_r = k_n (βR*)² of a contact.
  static double stiffness(double k_n, double reduced_radius) {
    return k_n * beta * beta * reduced_radius * reduced_radius;
  }
};

/// The SDS model as published: limit μ_r βR*|F_N| with the same β = 0.5.
struct SdsArms {
  static constexpr const char* name = "sds";
  static constexpr double beta = 0.5;
  static constexpr double limit_beta = 0.5;
};
/// The paper's constant torque held statically: the SDS spring and dashpot (β = 0.5) below a
/// limit of SRM12's own magnitude μ_r R*|F_N| (β_lim = 1). Rolling, it is SRM12 eq. 20; below the
/// threshold it holds like the Coulomb spring of the tangential part instead of creeping.
struct HeldSrm12Arms {
  static constexpr const char* name = "srm12-held";
  static constexpr double beta = 0.5;
  static constexpr double limit_beta = 1.0;
};
using RollingSpringDashpotSlider = RollingSpringDashpotSliderOf<SdsArms>;
using RollingHeldConstantTorque = RollingSpringDashpotSliderOf<HeldSrm12Arms>;
template <class Rolling>
inline constexpr bool is_rolling_spring_dashpot_slider = false;
template <class Arms, bool Turning>
inline constexpr bool is_rolling_spring_dashpot_slider<RollingSpringDashpotSliderOf<Arms, Turning>> = true;

// ---- twisting part ----

struct NoTwisting {
  static constexpr bool active = false;
  static constexpr bool dissipative_torque = false;
  static constexpr const char* name = "none";
  static void apply(const FrictionInputs&, ContactForces&) {}
};

/// SRM12 eq. 21: torque of magnitude μ_t r_c |F_N| about n opposing ω_tw = (ω_p − ω_q)·n,
/// r_c² = s_p² − l_p² the contact-circle radius; capped so it at most stops ω_tw within one step.
struct TwistingConstantTorque {
  static constexpr bool active = true;
  static constexpr bool dissipative_torque = true;
  static constexpr const char* name = "srm12";
  TIDEPILE_DEM_KERNEL static void apply(const FrictionInputs& in, ContactForces& out) {
    const ContactGeometry& g = in.geometry;
    const double twist_rad_s = (in.p.spin_pred - in.q.spin_pred).dot(g.normal);
    if (twist_rad_s == 0) return;
    const double contact_radius2 = std::max(0.0, g.radius_p_m * g.radius_p_m - g.lever_p_m * g.lever_p_m);
    const double response = (in.p.inv_inertia + in.q.inv_inertia) * in.dt_s;
    double magnitude = in.material.mu_t * std::sqrt(contact_radius2) * in.normal_force_N;
    if (magnitude * response > one_step_cap_fraction * std::abs(twist_rad_s))
      magnitude = one_step_cap_fraction * std::abs(twist_rad_s) / response;
    const Vec3 torque = (twist_rad_s > 0 ? -magnitude : magnitude) * g.normal;
    out.torque_p_Nm += torque;
    out.torque_q_Nm -= torque;
    out.friction_torque_p_Nm += torque;
  }
};

/// The composed model. damping_n/t are the dashpots C_n, C_t of this pair (SRM12 eq. 15).
template <class Tangential, class Rolling, class Twisting>
struct ContactModel {
  using tangential = Tangential;
  using rolling = Rolling;
  using twisting = Twisting;
  static constexpr bool needs_history = Tangential::active;
  static constexpr bool has_friction_torque = Rolling::dissipative_torque || Twisting::dissipative_torque;
  static constexpr bool has_rolling_history = Rolling::active && !Rolling::dissipative_torque;
  static constexpr bool has_torque =
      Tangential::active || Rolling::active || Twisting::active;  ///< else contacts are central

  static std::string name() {
    return std::string("tangential=") + Tangential::name + " rolling=" + Rolling::name + " twisting=" + Twisting::name;
  }

  TIDEPILE_DEM_KERNEL static ContactForces respond(const ContactGeometry& g, const SphereKinematics& p,
                                                   const SphereKinematics& q, const PairMaterial& material,
                                                   double damping_n, [[maybe_unused]] double damping_t, double dt_s,
                                                   [[maybe_unused]] double spring_dt_s, [[maybe_unused]] Vec3& spring_m,
                                                   [[maybe_unused]] Vec3& rolling_rad) {
    ContactForces out;
    const Vec3& n = g.normal;
    // the spin terms of u are normal to n: u·n needs the centre velocities only
    const Vec3 dv_pred = q.velocity_pred - p.velocity_pred;
    const double u_n_pred = dv_pred.dot(n);
    // SRM12 eq. 16: F_N = −k_n x n + C_n u_n, on p
    const double normal_N = -material.k_n_kg_s2 * g.overlap_m + damping_n * u_n_pred;
    out.force_p_N = normal_N * n;
    out.dissipated_J = damping_n * u_n_pred * u_n_pred * dt_s;
    [[maybe_unused]] const FrictionInputs in{g, p, q, material, std::abs(normal_N), dt_s, spring_dt_s, damping_n};
    if constexpr (Tangential::active) {
      // with the half-step velocities, the half-step geometry (ContactGeometry)
      const Vec3 u_half = contact_velocity(g.normal_half, g.lever_p_half_m, g.lever_q_half_m, p.velocity_half,
                                           p.spin_half, q.velocity_half, q.spin_half);
      const Vec3 u_t_half = u_half - u_half.dot(n) * n;
      Vec3 u_t_pred = Vec3::Zero();  // only the tangential dashpot needs it
      if (damping_t != 0) {
        const Vec3 u_pred = dv_pred + n.cross(g.lever_q_m * q.spin_pred + g.lever_p_m * p.spin_pred);
        u_t_pred = u_pred - u_n_pred * n;
      }
      Tangential::apply(in, u_t_half, u_t_pred, damping_t, spring_m, out);
    }
    if constexpr (Rolling::active) Rolling::apply(in, rolling_rad, out);
    if constexpr (Twisting::active) Twisting::apply(in, out);
    return out;
  }
};

}  // namespace tidepile::dem
