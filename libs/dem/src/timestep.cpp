#include "tidepile/dem/timestep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tidepile/core/constants.hpp"
#include "tidepile/dem/contact_params.hpp"

namespace tidepile::dem {

namespace {

double sphere_mass_kg(double radius_m, double density_kg_m3) {
  return 4.0 / 3.0 * pi * radius_m * radius_m * radius_m * density_kg_m3;
}

/// Largest stable leapfrog step of a damped oscillator of angular frequency ω, damping ratio ξ:
/// the amplification stays ≤ 1 while ω dt ≤ 2 (sqrt(1 + ξ²) − ξ).
double leapfrog_limit_s(double omega_rad_s, double xi) { return 2.0 * (std::sqrt(1.0 + xi * xi) - xi) / omega_rad_s; }

}  // namespace

ContactReport analyse_contacts(const GrainScale& s) {
  ContactReport r;
  const Material& m = s.material;
  r.mass_min_kg = sphere_mass_kg(s.radius_min_m, s.density_kg_m3);
  r.mass_max_kg = sphere_mass_kg(s.radius_max_m, s.density_kg_m3);
  r.reduced_mass_min_kg = r.mass_min_kg / 2.0;
  r.c_n_kg_s = damping_coefficient_kg_s(m.k_n_kg_s2, r.reduced_mass_min_kg, m.eps_n);
  r.c_t_kg_s = damping_coefficient_kg_s(m.k_t_kg_s2, r.reduced_mass_min_kg, m.eps_t);
  r.damping_ratio = damping_ratio(m.k_n_kg_s2, r.reduced_mass_min_kg, m.eps_n);
  r.contact_duration_s = contact_duration_s(m.k_n_kg_s2, r.reduced_mass_min_kg, m.eps_n);
  r.dt_recommended_s = r.contact_duration_s / s.samples_per_contact;
  r.dt_coarsest_s = r.contact_duration_s / min_steps_per_contact;
  // Tangential spring on two rolling spheres: effective mass (2/7) μ for solid spheres (I = 2/5 m s²).
  const double omega_n = std::sqrt(m.k_n_kg_s2 / r.reduced_mass_min_kg);
  const double omega_t = std::sqrt(m.k_t_kg_s2 / (2.0 / 7.0 * r.reduced_mass_min_kg));
  const double xi_t =
      m.k_t_kg_s2 > 0 ? r.c_t_kg_s / (2.0 * std::sqrt(m.k_t_kg_s2 * 2.0 / 7.0 * r.reduced_mass_min_kg)) : 0;
  r.dt_stability_s = std::min(leapfrog_limit_s(omega_n, r.damping_ratio),
                              m.k_t_kg_s2 > 0 ? leapfrog_limit_s(omega_t, xi_t) : INFINITY);
  // SRM12 eq. 4: k_n ~ m (v/x)² gives the impact overlap x = v sqrt(m/k_n) (a wall: μ = m).
  r.overlap_impact = s.impact_speed_m_s * std::sqrt(r.mass_max_kg / m.k_n_kg_s2) / s.radius_max_m;
  // SRM12 eq. 5: k_n ~ φ ρ g H s / x (x as a fraction of s) gives the static overlap under a pile of height H.
  r.overlap_static =
      s.packing_fraction * s.density_kg_m3 * s.gravity_m_s2 * s.pile_height_m * s.radius_max_m / m.k_n_kg_s2;
  return r;
}

std::vector<std::string> check_timestep(const ContactReport& r, double dt_s, double overlap_tolerance) {
  std::vector<std::string> problems;
  if (dt_s >= r.dt_stability_s)
    problems.push_back(
        fmt::format("dt = {:.4g} s is at or beyond the leapfrog stability limit {:.4g} s of the "
                    "stiffest contact: the run would blow up (lower dt or k_n)",
                    dt_s, r.dt_stability_s));
  if (dt_s > r.dt_coarsest_s)
    problems.push_back(
        fmt::format("dt = {:.4g} s resolves a contact of {:.4g} s with only {:.1f} steps; at least 10 "
                    "are needed (Schwartz et al. 2012 eq. 39), {:.0f} recommended (dt = {:.4g} s)",
                    dt_s, r.contact_duration_s, r.contact_duration_s / dt_s, r.contact_duration_s / r.dt_recommended_s,
                    r.dt_recommended_s));
  if (r.overlap_impact > overlap_tolerance)
    problems.push_back(
        fmt::format("impacts overlap {:.3g}% of a radius, above the {:.3g}% tolerance: raise k_n or "
                    "lower the impact speed",
                    100 * r.overlap_impact, 100 * overlap_tolerance));
  if (r.overlap_static > overlap_tolerance)
    problems.push_back(
        fmt::format("the pile's weight overlaps grains by {:.3g}% of a radius, above the {:.3g}% "
                    "tolerance: raise k_n",
                    100 * r.overlap_static, 100 * overlap_tolerance));
  return problems;
}

}  // namespace tidepile::dem
