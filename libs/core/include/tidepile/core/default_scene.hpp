#pragma once
// The default scene of SPEC §3 (Apophis, 13 April 2029), in one place. Stage parameter tables
// take their defaults from here; nothing in the code may depend on these values otherwise.

namespace tidepile::default_scene {

// Sandpile grains (paper §2.1): truncated power law of mean 1.46 cm within 1.17–1.75 cm.
inline constexpr double grain_radius_mean_m = 0.0146;
inline constexpr double grain_radius_min_m = 0.0117;
inline constexpr double grain_radius_max_m = 0.0175;
/// Not given by the paper; glass and gravel analogues (SPEC §3).
inline constexpr double grain_density_kg_m3 = 2500.0;
inline constexpr long long sandpile_free_grains = 1683;
/// Mean surface gravity of the default body, the sandpile is built under it.
inline constexpr double surface_gravity_m_s2 = 1.0e-4;
/// Critical speed below which grain motion is numerical noise (paper §3.3).
inline constexpr double critical_speed_m_s = 1.0e-10;

// Planet (SPEC §3).
inline constexpr double planet_gm_m3_s2 = 3.986004418e14;
inline constexpr double planet_radius_m = 6371.0e3;

}  // namespace tidepile::default_scene
