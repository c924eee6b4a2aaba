#pragma once
// Mathematical constants and constants of nature only. Physical quantities of a scene (GM, radii, densities)
// are parameters with defaults in their stage's table, never constants.
#include <numbers>

namespace tidepile {
inline constexpr double pi = std::numbers::pi;
inline constexpr double deg_per_rad = 180.0 / std::numbers::pi;
inline constexpr double rad_per_deg = std::numbers::pi / 180.0;
inline constexpr double seconds_per_hour = 3600.0;
/// Newtonian constant of gravitation, CODATA 2018 (a constant of nature, not a scene parameter).
inline constexpr double gravitational_constant_m3_kg_s2 = 6.67430e-11;
}  // namespace tidepile
