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

// Asteroid body model (SPEC §3, paper §2.2 and §3.1).
/// Tri-axial ellipsoid axis ratios a : b : c (Scheeres et al. 2005).
inline constexpr double shape_ratio_x = 1.4;
inline constexpr double shape_ratio_y = 1.0;
inline constexpr double shape_ratio_z = 0.8;
/// Radius of the sphere of equal volume (Mueller et al. 2013).
inline constexpr double equivalent_radius_m = 162.5;
inline constexpr double body_mass_kg = 4.0e10;
/// The paper's stated bulk density; with the volume above it gives 4.3e10 kg, not 4e10 kg (SPEC §3).
inline constexpr double bulk_density_kg_m3 = 2400.0;
/// Equal spheres of the rigid close-packed model (paper §2.2, Fig. 4).
inline constexpr long long lattice_sphere_count = 2855;
/// Bimodal model (paper §3.1, Fig. 5): 181 big and 1569 small spheres.
inline constexpr double bimodal_big_radius_m = 19.3;
inline constexpr long long bimodal_big_count = 181;
inline constexpr double bimodal_small_radius_m = 9.7;
inline constexpr long long bimodal_small_count = 1569;
/// Spin about the maximum-moment axis (Tholen et al. 2013).
inline constexpr double spin_period_h = 30.4;

// Encounter (SPEC §3): perigee conditions (Giorgini et al. 2008) and where the record starts/ends.
inline constexpr double perigee_distance_planet_radii = 5.6;
inline constexpr double perigee_speed_m_s = 8400.0;
inline constexpr double start_distance_planet_radii = 18.0;
inline constexpr double end_distance_planet_radii = 18.0;

}  // namespace tidepile::default_scene

namespace tidepile::default_scene {

// Sandpile construction (tidepile-sandpile, docs/sandpile.md): not given by the paper, which says
// only "dropped through a funnel from a low height onto the rough surface" (§2.1).
/// Rough-floor disk radius: keeps the widest default pile (smooth) off the edge.
inline constexpr double sandpile_floor_radius_m = 0.8;
/// Funnel outlet above the floor plane, its radius, top (hopper) radius and cone length.
inline constexpr double sandpile_funnel_outlet_height_m = 0.15;
inline constexpr double sandpile_funnel_outlet_radius_m = 0.15;
inline constexpr double sandpile_funnel_top_radius_m = 0.3;
inline constexpr double sandpile_funnel_cone_height_m = 0.25;

}  // namespace tidepile::default_scene
