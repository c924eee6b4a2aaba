#pragma once

namespace tidepile::dem {

/// Dashpot coefficient from a restitution coefficient (Schwartz et al. 2012 eq. 15):
/// C = −2 ln ε · sqrt(k μ / (π² + ln² ε)); zero for ε = 1. Units kg/s.
double damping_coefficient_kg_s(double k_kg_s2, double reduced_mass_kg, double restitution);

/// Damping ratio ξ = C / (2 sqrt(k μ)) of the normal spring–dashpot (dimensionless).
double damping_ratio(double k_kg_s2, double reduced_mass_kg, double restitution);

/// Contact duration t_c = π sqrt(μ / (k (1 − ξ²))) (Schwartz et al. 2012 eq. 36–38). Seconds.
double contact_duration_s(double k_kg_s2, double reduced_mass_kg, double restitution);

}  // namespace tidepile::dem
