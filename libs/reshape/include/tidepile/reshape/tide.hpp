#pragma once
// The planet's gravity on every boulder along the flyby's Kepler orbit, in the frame of the pile's
// centre of mass (axes fixed in inertial space): the tidal term g_P(R_C + r_i) − ⟨g_P⟩ (docs/reshape.md).
#include "tidepile/body/kepler.hpp"
#include "tidepile/core/vec.hpp"
#include "tidepile/dem/force_terms.hpp"

namespace tidepile::reshape {

/// When and how the orbit is attached to the simulation: orbit time t_orbit = t_sim − sim_start_s +
/// orbit_start_s (t_orbit = 0 at perigee) and the rotation taking simulation axes to SPC.
struct TideClock {
  double sim_start_s = 0;
  double orbit_start_s = 0;
  Mat3 sim_to_spc = Mat3::Identity();
  [[nodiscard]] double orbit_time_s(double sim_time_s) const { return sim_time_s - sim_start_s + orbit_start_s; }
};

/// Force term: F_i = m_i [g_P(x_i) − Σ_j m_j g_P(x_j)/M], x relative to the planet, g_P = −GM x/|x|³
/// (Newton). The centre of mass R_C(t) follows the Kepler orbit of body::KeplerOrbit (the flyby's
/// orbit, SPC: planet at the origin, perigee on +x at t = 0). Subtracting the mass-weighted mean
/// makes the net force exactly zero, so the centre of mass stays put in the simulation frame; the
/// orbit's own departure from Kepler (the body's quadrupole) is O((size/d)²) ~ 1e-11 and neglected.
/// Adds nothing until armed.
class PlanetTide final : public dem::ForceTerm {
 public:
  PlanetTide(double gm_m3_s2, double perigee_distance_m, double perigee_speed_m_s);
  [[nodiscard]] std::string name() const override { return "planet_tide"; }
  void add_forces(const dem::ForceContext& context, std::span<Vec3> force_N) const override;
  void arm(const TideClock& clock) { clock_ = clock, armed_ = true; }
  [[nodiscard]] const body::KeplerOrbit& orbit() const { return orbit_; }
  /// The planet's position relative to the pile's centre of mass, in simulation axes, at sim time t.
  [[nodiscard]] Vec3 planet_position_sim_m(double sim_time_s) const;
  /// Planet distance at orbit time t (0 at perigee), armed or not.
  [[nodiscard]] double distance_m(double orbit_time_s) const { return orbit_.state_at(orbit_time_s).position_m.norm(); }

 private:
  double gm_;
  body::KeplerOrbit orbit_;
  TideClock clock_;
  bool armed_ = false;
};

}  // namespace tidepile::reshape
