// The body of test_contact_lanes.cpp's check, included once per lane copy with LANES (the
// namespace) and the matching `#pragma GCC target`: like the library's copies, it must be compiled
// for that instruction set alone. No include guard, on purpose.
namespace LANES {
namespace L = tidepile::dem::detail::lanes::LANES;

inline void set(L::V3& v, int l, const Vec3& w) { v.x[l] = w.x(), v.y[l] = w.y(), v.z[l] = w.z(); }

/// Fills lane l of c from one random contact (and returns it for the scalar model).
inline RandomContact fill_lane(L::Contacts& c, int l, Rng& rng) {
  const RandomContact x = random_contact(rng);
  set(c.dx, l, x.dx);
  c.distance2[l] = x.distance2, c.radius_p[l] = x.radius_p, c.radius_q[l] = x.radius_q;
  c.reduced_radius[l] = x.reduced_radius;
  c.k_n[l] = x.material.k_n_kg_s2, c.k_t[l] = x.material.k_t_kg_s2, c.mu_s[l] = x.material.mu_s;
  c.mu_r[l] = x.material.mu_r, c.mu_t[l] = x.material.mu_t;
  c.damping_n[l] = x.damping_n, c.damping_t[l] = x.damping_t;
  L::Body* bodies[2] = {&c.p, &c.q};
  for (int b = 0; b < 2; ++b) {
    set(bodies[b]->velocity_half, l, x.velocity_half[b]), set(bodies[b]->spin_half, l, x.spin_half[b]);
    set(bodies[b]->velocity_pred, l, x.velocity_pred[b]), set(bodies[b]->spin_pred, l, x.spin_pred[b]);
    bodies[b]->inv_inertia[l] = x.inv_inertia[b];
  }
  set(c.spring_m, l, x.spring_m), set(c.rolling_rad, l, x.rolling_rad);
  return x;
}

/// Contacts (of `sets` full sets of lanes) whose lane results differ from the scalar model's.
template <class Model>
int mismatches(int sets, Rng& rng) {
  int bad = 0;
  for (int set = 0; set < sets; ++set) {
    L::Contacts c;
    RandomContact x[L::width];
    for (int l = 0; l < L::width; ++l) x[l] = fill_lane(c, l, rng);
    const double spring_dt = set % 7 == 0 ? 0.0 : lane_dt_s;  // the initial evaluation advances no spring
    const L::Forces f = L::respond<Model>(c, lane_dt_s, spring_dt);
    for (int l = 0; l < L::width; ++l) {
      const ContactForces scalar = scalar_respond<Model>(x[l], lane_dt_s, spring_dt);
      bool same = same_bits(scalar.force_p_N, L::lane(f.force_p, l)) &&
                  same_bits(scalar.torque_p_Nm, L::lane(f.torque_p, l)) &&
                  same_bits(scalar.torque_q_Nm, L::lane(f.torque_q, l)) &&
                  same_bits(scalar.friction_torque_p_Nm, L::lane(f.friction_torque_p, l)) &&
                  same_bits(scalar.dissipated_J, f.dissipated[l]) && same_bits(x[l].spring_m, L::lane(c.spring_m, l));
      if constexpr (Model::has_rolling_history) same = same && same_bits(x[l].rolling_rad, L::lane(c.rolling_rad, l));
      bad += same ? 0 : 1;
    }
  }
  return bad;
}

/// Mismatches of every transcribed model with tangential part T (ContactLanes' list); a turning
/// spring's rolling springs turn too (make_contact_pass).
template <class T>
int models_with(int sets, Rng& rng) {
  using Sds = RollingSpringDashpotSliderOf<SdsArms, T::turning>;
  using Held = RollingSpringDashpotSliderOf<HeldSrm12Arms, T::turning>;
  return mismatches<ContactModel<T, NoRolling, NoTwisting>>(sets, rng) +
         mismatches<ContactModel<T, NoRolling, TwistingConstantTorque>>(sets, rng) +
         mismatches<ContactModel<T, RollingConstantTorque, NoTwisting>>(sets, rng) +
         mismatches<ContactModel<T, RollingConstantTorque, TwistingConstantTorque>>(sets, rng) +
         mismatches<ContactModel<T, Sds, NoTwisting>>(sets, rng) +
         mismatches<ContactModel<T, Sds, TwistingConstantTorque>>(sets, rng) +
         mismatches<ContactModel<T, Held, NoTwisting>>(sets, rng) +
         mismatches<ContactModel<T, Held, TwistingConstantTorque>>(sets, rng);
}

inline int all_models(int sets, Rng& rng) {
  return models_with<TangentialSpring>(sets, rng) + models_with<TurningTangentialSpring>(sets, rng);
}
}  // namespace LANES
