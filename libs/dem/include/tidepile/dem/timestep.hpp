#pragma once
#include <string>
#include <vector>

#include "tidepile/dem/material.hpp"

namespace tidepile::dem {

/// Fewest steps that resolve a contact: a coarser step misses its dynamics (SRM12 eq. 39).
inline constexpr double min_steps_per_contact = 10;

/// The scale of a granular scene, from which contact constants and the time step follow.
struct GrainScale {
  Material material;
  double radius_min_m = 0;
  double radius_max_m = 0;
  double density_kg_m3 = 0;
  double gravity_m_s2 = 0;
  double impact_speed_m_s = 0;  ///< largest expected speed (e.g. sqrt(2 g h) for a drop of height h)
  double pile_height_m = 0;     ///< height of the resting pile (static overlap)
  double packing_fraction = 0.6;
  double samples_per_contact = 30;  ///< dt = t_c / samples
};

/// Contact constants and time-step bounds of a scene (Schwartz et al. 2012 §2.4–2.5).
struct ContactReport {
  double mass_min_kg = 0, mass_max_kg = 0;
  double reduced_mass_min_kg = 0;     ///< two smallest grains: the shortest contact
  double c_n_kg_s = 0, c_t_kg_s = 0;  ///< dashpots of that contact
  double damping_ratio = 0;
  double contact_duration_s = 0;
  double dt_recommended_s = 0;
  double dt_coarsest_s = 0;   ///< t_c/min_steps_per_contact: coarser misses the contact dynamics
  double dt_stability_s = 0;  ///< leapfrog limit of the stiffest mode (normal or tangential)
  double overlap_impact = 0;  ///< largest grain hitting a wall at the impact speed, / its radius
  double overlap_static = 0;  ///< largest grain at the bottom of the pile, / its radius
};

ContactReport analyse_contacts(const GrainScale& scale);

/// Problems with running the scene at time step dt (empty when consistent): dt beyond the
/// coarsest useful step or the stability limit, overlaps beyond `overlap_tolerance` of a radius.
std::vector<std::string> check_timestep(const ContactReport& report, double dt_s, double overlap_tolerance);

}  // namespace tidepile::dem
