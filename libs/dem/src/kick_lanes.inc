// The kicks of `width` consecutive grains on SIMD lanes: kick_grains' grain (simulation.cpp:
// half_kick_of, kick_grain with the limiter, kick_drift_grain) transcribed operation for operation,
// so each lane rounds exactly as the scalar grain does (test
// Determinism.LaneAndBaselineKernelsBitIdentical, whose baseline kicks grain by grain).
// Included by contact_lanes.hpp per instruction set after contact_lanes.inc, whose lane types it
// uses. No include guard, on purpose.

namespace tidepile::dem::detail::lanes::TIDEPILE_LANES_NS {

#if TIDEPILE_LANES_WIDTH == 8
/// `width` consecutive Vec3 (x y z x y z ...) as x, y and z lanes: three loads and six permutes.
TIDEPILE_LANE V3 load3(const Vec3* values) {
  const double* d = values->data();
  const D4 a = load(d), b = load(d + 8), c = load(d + 16);
  const D4 x = __builtin_shufflevector(a, b, 0, 3, 6, 9, 12, 15, 0, 0);
  const D4 y = __builtin_shufflevector(a, b, 1, 4, 7, 10, 13, 0, 0, 0);
  const D4 z = __builtin_shufflevector(a, b, 2, 5, 8, 11, 14, 0, 0, 0);
  return {__builtin_shufflevector(x, c, 0, 1, 2, 3, 4, 5, 10, 13),
          __builtin_shufflevector(y, c, 0, 1, 2, 3, 4, 8, 11, 14),
          __builtin_shufflevector(z, c, 0, 1, 2, 3, 4, 9, 12, 15)};
}
/// load3's inverse.
TIDEPILE_LANE void store3(Vec3* values, const V3& v) {
  const D4 a =
      __builtin_shufflevector(__builtin_shufflevector(v.x, v.y, 0, 8, 0, 1, 9, 0, 2, 10), v.z, 0, 1, 8, 3, 4, 9, 6, 7);
  const D4 b = __builtin_shufflevector(__builtin_shufflevector(v.x, v.y, 0, 3, 11, 0, 4, 12, 0, 5), v.z, 10, 1, 2, 11,
                                       4, 5, 12, 7);
  const D4 c = __builtin_shufflevector(__builtin_shufflevector(v.x, v.y, 13, 0, 6, 14, 0, 7, 15, 0), v.z, 0, 13, 2, 3,
                                       14, 5, 6, 15);
  double* d = values->data();
  std::memcpy(d, &a, sizeof a), std::memcpy(d + 8, &b, sizeof b), std::memcpy(d + 16, &c, sizeof c);
}
#else
TIDEPILE_LANE V3 load3(const Vec3* values) {
  const double* d = values->data();
  const D4 a = load(d), b = load(d + 4), c = load(d + 8);
  const D4 x = __builtin_shufflevector(a, b, 0, 3, 6, 0);
  const D4 y = __builtin_shufflevector(a, b, 1, 4, 7, 0);
  const D4 z = __builtin_shufflevector(a, b, 2, 5, 0, 0);
  return {__builtin_shufflevector(x, c, 0, 1, 2, 5), __builtin_shufflevector(y, c, 0, 1, 2, 6),
          __builtin_shufflevector(z, c, 0, 1, 4, 7)};
}
TIDEPILE_LANE void store3(Vec3* values, const V3& v) {
  const D4 a = __builtin_shufflevector(__builtin_shufflevector(v.x, v.y, 0, 4, 0, 1), v.z, 0, 1, 4, 3);
  const D4 b = __builtin_shufflevector(__builtin_shufflevector(v.x, v.y, 5, 0, 2, 6), v.z, 0, 5, 2, 3);
  const D4 c = __builtin_shufflevector(__builtin_shufflevector(v.x, v.y, 0, 3, 7, 0), v.z, 6, 1, 2, 7);
  double* d = values->data();
  std::memcpy(d, &a, sizeof a), std::memcpy(d + 4, &b, sizeof b), std::memcpy(d + 8, &c, sizeof c);
}
#endif
TIDEPILE_LANE void store(double* values, D4 v) { std::memcpy(values, &v, sizeof v); }

/// book_friction_torque_work: the work of the friction torque over the half-kick, dissipated.
TIDEPILE_LANE D4 booked_friction_work(D4 dissipated, const V3& friction_torque, const V3& w, const V3& dw,
                                      double half_dt) {
  return dissipated - dot(friction_torque, w + 0.5 * dw) * half_dt;
}

/// wrap_position on one axis of length hi − lo.
TIDEPILE_LANE D4 wrapped(D4 x, double lo, double hi) {
  return select(x >= hi, x - (hi - lo), select(x < lo, x + (hi - lo), x));
}

/// kick_grains for grains first, ..., first + width − 1: the same operations per grain, in the same
/// order. Returns the largest squared displacement since the last list build among them (with
/// `first_half`; else 0).
template <bool external, bool limited, bool second, bool first_half>
[[gnu::noinline]] double kick_set(EngineState& s, std::size_t first, double half_dt, double dt, double v_c) {
  Particles& p = s.particles;
  const bool friction = !s.friction_torque_Nm.empty();
  const V3 friction_torque = friction ? load3(&s.friction_torque_Nm[first]) : zero3();
  D4 dissipated = friction ? load(&s.dissipated_J[first]) : splat(0.0);
  // half_kick_of
  V3 force = load3(&s.contact_force_N[first]);
  V3 external_force = zero3();
  if constexpr (external) {
    external_force = load3(&s.external_force_N[first]);
    force = force + external_force;
  }
  const V3 torque = load3(&s.torque_Nm[first]);
  const V3 dv = (load(&p.inv_mass_1_kg[first]) * half_dt) * force;
  const V3 dw = (load(&p.inv_inertia_1_kg_m2[first]) * half_dt) * torque;
  V3 v = load3(&p.velocity_m_s[first]);
  V3 w = load3(&p.spin_rad_s[first]);
  D4 work = splat(0.0);
  if constexpr (external) work = load(&s.external_work_J[first]);
  if constexpr (second) {  // kick_grain
    const V3 v_new = v + dv;
    if constexpr (external) work = work + dot(external_force, v + v_new) * (0.5 * half_dt);
    v = v_new;
    if (friction) dissipated = booked_friction_work(dissipated, friction_torque, w, dw, half_dt);
    w = w + dw;
    if constexpr (limited) {  // limit_critical_speed
      v = select((squared_norm(v) < v_c * v_c) & (dot(v, force) < 0.0), zero3(), v);
      const D4 w_c = splat(v_c) / load(&p.radius_m[first]);
      w = select((squared_norm(w) < w_c * w_c) & (dot(w, torque) < 0.0), zero3(), w);
    }
  }
  double max_displacement2 = 0;
  if constexpr (first_half) {  // kick_drift_grain
    if (friction) dissipated = booked_friction_work(dissipated, friction_torque, w, dw, half_dt);
    const V3 v_half = v + dv;
    if constexpr (external) work = work + dot(external_force, v + v_half) * (0.5 * half_dt);
    v = v_half;
    w = w + dw;
    const V3 step = dt * v_half;
    V3 position = load3(&p.position_m[first]) + step;
    const Box& box = s.config.box;
    if (box.periodic_x) position.x = wrapped(position.x, box.lo_m.x(), box.hi_m.x());
    if (box.periodic_y) position.y = wrapped(position.y, box.lo_m.y(), box.hi_m.y());
    store3(&p.position_m[first], position);
    const V3 displacement = load3(&s.displacement_m[first]) + step;
    store3(&s.displacement_m[first], displacement);
    store3(&s.velocity_pred[first], v_half + dv);
    store3(&s.spin_pred[first], w + dw);
    store3(&s.contact_force_N[first], zero3());
    store3(&s.torque_Nm[first], zero3());
    if (friction) store3(&s.friction_torque_Nm[first], zero3());
    if constexpr (external) store3(&s.external_force_N[first], zero3());
    const D4 displacement2 = squared_norm(displacement);
    for (int l = 0; l < width; ++l) max_displacement2 = std::max(max_displacement2, displacement2[l]);
  }
  store3(&p.velocity_m_s[first], v);
  store3(&p.spin_rad_s[first], w);
  if constexpr (external) store(&s.external_work_J[first], work);
  if (friction) store(&s.dissipated_J[first], dissipated);
  return max_displacement2;
}

}  // namespace tidepile::dem::detail::lanes::TIDEPILE_LANES_NS
