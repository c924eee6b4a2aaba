// The body of contact_lanes.hpp, included once per instruction set with TIDEPILE_LANES_NS (the
// namespace), TIDEPILE_LANES_WIDTH (doubles per vector) and the matching `#pragma GCC target`
// set: every function here is compiled for that set alone. No include guard, on purpose.

namespace tidepile::dem::detail::lanes::TIDEPILE_LANES_NS {

inline constexpr int width = TIDEPILE_LANES_WIDTH;
using D4 = double __attribute__((vector_size(8 * TIDEPILE_LANES_WIDTH)));
using M4 = long long __attribute__((vector_size(8 * TIDEPILE_LANES_WIDTH)));  ///< a comparison: all ones or zero

TIDEPILE_LANE D4 splat(double v) {
  D4 r;
  for (int l = 0; l < width; ++l) r[l] = v;
  return r;
}
#if TIDEPILE_LANES_WIDTH == 8
// the zero-masked form: _mm512_sqrt_pd trips GCC 12's -Wmaybe-uninitialized inside the intrinsic
TIDEPILE_LANE D4 sqrt(D4 v) { return _mm512_maskz_sqrt_pd(0xff, v); }
TIDEPILE_LANE bool any(M4 m) {
  return _mm512_test_epi64_mask(reinterpret_cast<__m512i>(m), reinterpret_cast<__m512i>(m)) != 0;
}
#else
TIDEPILE_LANE D4 sqrt(D4 v) { return _mm256_sqrt_pd(v); }
/// Whether any lane is set: the rarely taken sides (a slider that slips, a capped torque) are
/// computed only for a set of lanes that needs them.
TIDEPILE_LANE bool any(M4 m) { return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) != 0; }
#endif
/// Clears the sign bit, as fabs.
TIDEPILE_LANE D4 abs(D4 v) {
  return reinterpret_cast<D4>(reinterpret_cast<M4>(v) & ~reinterpret_cast<M4>(splat(-0.0)));
}
TIDEPILE_LANE D4 select(M4 take_a, D4 a, D4 b) { return take_a ? a : b; }

/// A 3-vector of lanes; the operations are Eigen's on Vec3, in its order of evaluation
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
  D4 r;
  for (int l = 0; l < width; ++l) r[l] = values[index[l]];
  return r;
}
/// Four 3-vectors as (x, y, z, 0) rows, read with a masked load (never past the vector's 24 bytes),
/// transposed to x, y, z of four lanes.
TIDEPILE_LANE void gather4(const Vec3* values, const std::size_t* index, __m256d& x, __m256d& y, __m256d& z) {
  const __m256i xyz = _mm256_set_epi64x(0, -1, -1, -1);
  const __m256d r0 = _mm256_maskload_pd(values[index[0]].data(), xyz);
  const __m256d r1 = _mm256_maskload_pd(values[index[1]].data(), xyz);
  const __m256d r2 = _mm256_maskload_pd(values[index[2]].data(), xyz);
  const __m256d r3 = _mm256_maskload_pd(values[index[3]].data(), xyz);
  const __m256d xz01 = _mm256_unpacklo_pd(r0, r1), xz23 = _mm256_unpacklo_pd(r2, r3);  // x0 x1 z0 z1, x2 x3 z2 z3
  const __m256d y01 = _mm256_unpackhi_pd(r0, r1), y23 = _mm256_unpackhi_pd(r2, r3);    // y0 y1 0 0, y2 y3 0 0
  x = _mm256_permute2f128_pd(xz01, xz23, 0x20);
  y = _mm256_permute2f128_pd(y01, y23, 0x20);
  z = _mm256_permute2f128_pd(xz01, xz23, 0x31);
}
#if TIDEPILE_LANES_WIDTH == 8
/// Lanes 0–3 from lo, 4–7 from hi (not _mm512_insertf64x4, which trips GCC 12's
/// -Wmaybe-uninitialized inside the intrinsic).
TIDEPILE_LANE D4 join(__m256d lo, __m256d hi) { return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7); }
#endif
TIDEPILE_LANE V3 gather(const Vec3* values, const std::size_t* index) {
  __m256d x0, y0, z0;
  gather4(values, index, x0, y0, z0);
#if TIDEPILE_LANES_WIDTH == 8
  __m256d x1, y1, z1;
  gather4(values, index + 4, x1, y1, z1);
  return {join(x0, x1), join(y0, y1), join(z0, z1)};
#else
  return {x0, y0, z0};
#endif
}
TIDEPILE_LANE Vec3 lane(const V3& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }

/// One body's side of the contacts (SphereKinematics on lanes).
struct Body {
  V3 velocity_half, spin_half, velocity_pred, spin_pred;
  D4 inv_inertia;
};

/// The contacts' inputs: what ContactPassFor::pair hands the scalar model.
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
  if (any(over)) force = select(over, (limit / sqrt(force2)) * force, force);
  return over;
}

/// turn_about_normal.
TIDEPILE_LANE void turn_about_normal(V3& history, const V3& n, D4 phi) {
  const D4 length2 = squared_norm(history);
  const V3 turned = history + phi * cross(n, history);
  const D4 turned2 = squared_norm(turned);
  history = select(turned2 > 0.0, sqrt(length2 / turned2) * turned, history);
}

/// TangentialSpringOf<Turning>::apply.
template <bool Turning>
TIDEPILE_LANE void tangential(const Contacts& c, const Geometry& g, D4 normal_force, const V3& u_t_half,
                              const V3& u_t_pred, double dt_s, double spring_dt_s, V3& spring, Forces& out) {
  const V3& n = g.normal;
  keep_in_tangent_plane(spring, n);
  if constexpr (Turning) turn_about_normal(spring, n, dot(0.5 * (c.p.spin_half + c.q.spin_half), n) * spring_dt_s);
  const D4 before2 = squared_norm(spring);
  spring = spring + spring_dt_s * u_t_half;
  V3 force = c.k_t * spring + c.damping_t * u_t_pred;
  const M4 slipping = scale_to_limit(force, c.mu_s * normal_force);
  D4 loss = splat(0.0);
  if (any(slipping)) {
    const V3 reset = (force - c.damping_t * u_t_pred) / c.k_t;
    loss = select(slipping, c.k_t * dot(reset, u_t_half) * spring_dt_s - 0.5 * c.k_t * (squared_norm(reset) - before2),
                  loss);
    spring = select(slipping, reset, spring);
  }
  out.force_p = out.force_p + force;
  const V3 arm = cross(n, force);
  out.torque_p = out.torque_p + g.lever_p * arm;
  out.torque_q = out.torque_q + g.lever_q * arm;
  out.dissipated = out.dissipated + (c.damping_t * squared_norm(u_t_pred) * dt_s + loss);
}

/// A constant-torque friction magnitude capped so that it at most removes one_step_cap_fraction of
/// `rate` within a step (RollingConstantTorque, TwistingConstantTorque).
TIDEPILE_LANE D4 capped(D4 magnitude, D4 response, D4 rate) {
  const D4 cap = one_step_cap_fraction * rate;
  const M4 over = magnitude * response > cap;
  return any(over) ? select(over, cap / response, magnitude) : magnitude;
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

/// RollingSpringDashpotSliderOf<Arms, Turning>::apply.
template <class Rolling>
TIDEPILE_LANE void rolling_spring_dashpot_slider(const Contacts& c, const Geometry& g, D4 normal_force, double dt_s,
                                                 double spring_dt_s, V3& theta, Forces& out) {
  const V3& n = g.normal;
  const D4 arm2 = Rolling::beta * Rolling::beta * c.reduced_radius * c.reduced_radius;
  const D4 k_r = c.k_n * arm2, c_r = c.damping_n * arm2;
  keep_in_tangent_plane(theta, n);
  if constexpr (Rolling::turning)
    turn_about_normal(theta, n, dot(0.5 * (c.p.spin_half + c.q.spin_half), n) * spring_dt_s);
  const D4 before2 = squared_norm(theta);
  const V3 w_half_all = c.p.spin_half - c.q.spin_half;
  const V3 w_half = w_half_all - dot(w_half_all, n) * n;
  theta = theta + spring_dt_s * w_half;
  const V3 w_pred_all = c.p.spin_pred - c.q.spin_pred;
  const V3 w_pred = w_pred_all - dot(w_pred_all, n) * n;
  V3 torque = (-k_r) * theta - c_r * w_pred;
  const M4 slipping = scale_to_limit(torque, c.mu_r * Rolling::limit_beta * c.reduced_radius * normal_force);
  D4 loss = splat(0.0);
  if (any(slipping)) {
    const V3 reset = -(torque + c_r * w_pred) / k_r;
    loss = select(slipping, k_r * dot(reset, w_half) * spring_dt_s - 0.5 * k_r * (squared_norm(reset) - before2), loss);
    theta = select(slipping, reset, theta);
  }
  out.torque_p = out.torque_p + torque;
  out.torque_q = out.torque_q - torque;
  out.dissipated = out.dissipated + (c_r * squared_norm(w_pred) * dt_s + loss);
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

/// ContactModel<TangentialSpring, Rolling, Twisting>::respond for `width` touching, frictional pairs.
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
  tangential<Model::tangential::turning>(c, g, normal_force, u_t_half, u_t_pred, dt_s, spring_dt_s, c.spring_m, out);
  using Rolling = typename Model::rolling;
  if constexpr (std::is_same_v<Rolling, RollingConstantTorque>) {
    rolling_constant_torque(c, g, normal_force, dt_s, out);
  } else if constexpr (Model::has_rolling_history) {
    rolling_spring_dashpot_slider<Rolling>(c, g, normal_force, dt_s, spring_dt_s, c.rolling_rad, out);
  }
  if constexpr (Model::twisting::active) twisting_constant_torque(c, g, normal_force, dt_s, out);
  return out;
}

/// The touching frictional pairs of a run of rows, in row order, waiting for their lanes: an array
/// of each input, so that a set of lanes reads its separations with one vector load each. The scan
/// that fills it and the lanes' arithmetic that empties it are two loops in two functions: in one
/// loop the arithmetic's many live vectors pushed the scan's own values out of registers, to the
/// stack and back for every listed pair (docs/BENCHMARKS.md, "The scan apart from the lanes").
struct Touching {
  static constexpr int capacity = 8 * width;  ///< pairs scanned before their sets are computed
  // one set more: the unused lanes of a last, partial set repeat its first pair
  static constexpr int room = capacity + width;
  alignas(64) double dx_x[room];
  alignas(64) double dx_y[room];
  alignas(64) double dx_z[room];
  alignas(64) double distance2[room];
  std::size_t p[room], q[room], k[room];
  int count = 0;

  /// Entry `to` made a copy of entry `from`.
  TIDEPILE_LANE void copy(int from, int to) {
    dx_x[to] = dx_x[from], dx_y[to] = dx_y[from], dx_z[to] = dx_z[from], distance2[to] = distance2[from];
    p[to] = p[from], q[to] = q[from], k[to] = k[from];
  }
};

/// `width` consecutive doubles as one vector.
TIDEPILE_LANE D4 load(const double* values) {
  D4 r;
  std::memcpy(&r, values, sizeof r);
  return r;
}

TIDEPILE_LANE Body gather_body(const EngineState& s, const std::size_t* index) {
  const Particles& parts = s.particles;
  Body b;
  b.velocity_half = gather(parts.velocity_m_s.data(), index);
  b.spin_half = gather(parts.spin_rad_s.data(), index);
  b.velocity_pred = gather(s.velocity_pred.data(), index);
  b.spin_pred = gather(s.spin_pred.data(), index);
  for (int l = 0; l < width; ++l) b.inv_inertia[l] = s.kinematics(index[l]).inv_inertia;
  return b;
}

/// The lanes' inputs for the set of touching pairs from entry `first`: what ContactPassFor::pair
/// hands the scalar model for each.
template <class Model>
TIDEPILE_LANE Contacts gather_contacts(const EngineState& s, const Touching& t, int first) {
  const Particles& parts = s.particles;
  const PairList& list = s.pairs;
  const std::size_t* p = t.p + first;
  const std::size_t* q = t.q + first;
  const std::size_t* k = t.k + first;
  Contacts c;
  c.dx = {load(t.dx_x + first), load(t.dx_y + first), load(t.dx_z + first)};
  c.distance2 = load(t.distance2 + first);
  c.radius_p = gather(parts.radius_m.data(), p);
  c.radius_q = gather(parts.radius_m.data(), q);
  c.reduced_radius = gather(list.reduced_radius_m.data(), k);
  c.damping_n = gather(list.damping_n_kg_s.data(), k);
  c.damping_t = gather(list.damping_t_kg_s.data(), k);
  if (s.material_count == 1) {  // one material: the same parameters in every lane
    const PairMaterial& m = s.pair_materials[0];
    c.k_n = splat(m.k_n_kg_s2), c.k_t = splat(m.k_t_kg_s2), c.mu_s = splat(m.mu_s);
    c.mu_r = splat(m.mu_r), c.mu_t = splat(m.mu_t);
  } else {
    for (int l = 0; l < width; ++l) {
      const PairMaterial& m = s.material(parts.material[p[l]], parts.material[q[l]]);
      c.k_n[l] = m.k_n_kg_s2, c.k_t[l] = m.k_t_kg_s2, c.mu_s[l] = m.mu_s, c.mu_r[l] = m.mu_r, c.mu_t[l] = m.mu_t;
    }
  }
  c.p = gather_body(s, p);
  c.q = gather_body(s, q);
  c.spring_m = gather(list.spring_m.data(), k);
  if constexpr (Model::has_rolling_history) {
    c.rolling_rad = gather(list.rolling_rad.data(), k);
  } else {
    c.rolling_rad = zero3();  // never read, but copied with the rest
  }
  return c;
}

/// Computes the set of `count` touching pairs from entry `first` (its lanes beyond `count` are
/// copies, their results dropped), stores their histories and adds their results in order through
/// Pass::add_pair_result.
template <class Model, class Pass>
TIDEPILE_LANE void compute_set(EngineState& s, const ForcePass& pass, const Touching& t, int first, int count) {
  Contacts c = gather_contacts<Model>(s, t, first);
  const Forces f = respond<Model>(c, s.config.dt_s, pass.spring_dt_s);
  PairList& list = s.pairs;
  for (int l = 0; l < count; ++l) {
    const std::size_t k = t.k[first + l];
    list.spring_m[k] = lane(c.spring_m, l);
    if constexpr (Model::has_rolling_history) list.rolling_rad[k] = lane(c.rolling_rad, l);
    ContactForces out;
    out.force_p_N = lane(f.force_p, l);
    out.torque_p_Nm = lane(f.torque_p, l);
    out.torque_q_Nm = lane(f.torque_q, l);
    out.friction_torque_p_Nm = lane(f.friction_torque_p, l);
    out.dissipated_J = pass.record_dissipation ? f.dissipated[l] : 0.0;
    Pass::add_pair_result(s, t.p[first + l], k, out);
  }
}

/// Computes every waiting pair, `width` at a time in row order, and empties the buffer. Not
/// inlined into the scan, on purpose (Touching).
template <class Model, class Pass>
[[gnu::noinline]] void flush(EngineState& s, const ForcePass& pass, Touching& t) {
  const int full = t.count - t.count % width;
  for (int first = 0; first < full; first += width) compute_set<Model, Pass>(s, pass, t, first, width);
  if (full < t.count) {
    for (int i = t.count; i < full + width; ++i) t.copy(full, i);
    compute_set<Model, Pass>(s, pass, t, full, t.count - full);
  }
  t.count = 0;
}

/// A history kept where the pair touches and cleared to +0 where it does not, without a branch.
TIDEPILE_LANE void keep_if(Vec3& history, std::uint64_t keep_mask) {
  for (int c = 0; c < 3; ++c) history[c] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(history[c]) & keep_mask);
}

/// Pass::rows_of_block with the touching pairs computed `width` at a time, for a scene whose every
/// pair is frictional (ContactPassFor::row_kernel); every result is added in row order, so the
/// sums are those of the scalar rows. BranchFree (SimulationConfig::branch_free_scan_min_pairs):
/// every pair is written to the next free entry, which only a touching pair then keeps, and the
/// history of a pair that does not touch is cleared by a mask; otherwise a branch skips the pairs
/// that do not touch, and q's kinematics are prefetched for the flush.
template <class Model, class Pass, bool BranchFree>
std::size_t block_rows(EngineState& s, const ForcePass& pass, std::size_t block) {
  PairList& list = s.pairs;
  const Particles& parts = s.particles;
  const Vec3* position = parts.position_m.data();
  const double* radius = parts.radius_m.data();
  const int* partner = list.partner.data();
  Vec3* spring = list.spring_m.data();
  Vec3* rolling = list.rolling_rad.data();
  std::size_t touching = 0;
  Touching t;
  for (auto p = static_cast<std::size_t>(list.block_start[block]);
       p < static_cast<std::size_t>(list.block_start[block + 1]); ++p) {
    const Vec3 x_p = position[p];
    const double radius_p = radius[p];
    for (auto k = static_cast<std::size_t>(list.row_start[p]); k < static_cast<std::size_t>(list.row_start[p + 1]);
         ++k) {
      const auto q = static_cast<std::size_t>(partner[k]);
      Vec3 dx = position[q] - x_p;  // EngineState::separation(p, q)
      s.wrap_separation(dx);
      const double distance2 = dx.squaredNorm();
      const double reach = radius_p + radius[q];
      const bool touches = distance2 < reach * reach;
      if constexpr (BranchFree) {
        const std::uint64_t keep_mask = -static_cast<std::uint64_t>(touches);
        keep_if(spring[k], keep_mask);
        if constexpr (Model::has_rolling_history) keep_if(rolling[k], keep_mask);
      } else if (!touches) {
        spring[k].setZero();
        if constexpr (Model::has_rolling_history) rolling[k].setZero();
        continue;
      }
      const int i = t.count;
      t.p[i] = p, t.q[i] = q, t.k[i] = k, t.distance2[i] = distance2;
      t.dx_x[i] = dx.x(), t.dx_y[i] = dx.y(), t.dx_z[i] = dx.z();
      t.count += static_cast<int>(touches);
      if constexpr (!BranchFree) {
        // q's kinematics are first read at the flush, up to Touching::capacity pairs later: ask
        // for them now (docs/BENCHMARKS.md: 0.984 of the time on bed20000, none on pile2000,
        // which fits in L2)
        __builtin_prefetch(&parts.velocity_m_s[q]), __builtin_prefetch(&parts.spin_rad_s[q]);
        __builtin_prefetch(&s.velocity_pred[q]), __builtin_prefetch(&s.spin_pred[q]);
      }
      if (t.count == Touching::capacity) {
        touching += static_cast<std::size_t>(t.count);
        flush<Model, Pass>(s, pass, t);
      }
    }
  }
  touching += static_cast<std::size_t>(t.count);
  flush<Model, Pass>(s, pass, t);
  return touching;
}

}  // namespace tidepile::dem::detail::lanes::TIDEPILE_LANES_NS
