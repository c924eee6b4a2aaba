#pragma once

namespace tidepile {

/// Carlson's symmetric elliptic integral of the second kind,
/// R_D(x, y, z) = 3/2 ∫₀^∞ dt / ((t + z) sqrt((t + x)(t + y)(t + z))), x, y ≥ 0 (not both 0), z > 0.
/// Duplication algorithm with the fifth-order series (Carlson 1995, Numer. Algorithms 10, 13–26);
/// relative error below 1e-15.
double carlson_rd(double x, double y, double z);

}  // namespace tidepile
