#pragma once
// Mathematical constants only. Physical quantities of a scene (GM, radii, densities)
// are parameters with defaults in their stage's table, never constants.
#include <numbers>

namespace tidepile {
inline constexpr double pi = std::numbers::pi;
inline constexpr double deg_per_rad = 180.0 / std::numbers::pi;
inline constexpr double rad_per_deg = std::numbers::pi / 180.0;
inline constexpr double seconds_per_hour = 3600.0;
}  // namespace tidepile
