#include "tidepile/dem/contact_params.hpp"

#include <cmath>

#include "tidepile/core/constants.hpp"

namespace tidepile::dem {

double damping_coefficient_kg_s(double k_kg_s2, double reduced_mass_kg, double restitution) {
  const double log_eps = std::log(restitution);
  // Schwartz et al. 2012 eq. 15
  return (-2.0 * log_eps + 0.0) * std::sqrt(k_kg_s2 * reduced_mass_kg / (pi * pi + log_eps * log_eps));
}

double damping_ratio(double k_kg_s2, double reduced_mass_kg, double restitution) {
  return damping_coefficient_kg_s(k_kg_s2, reduced_mass_kg, restitution) / (2.0 * std::sqrt(k_kg_s2 * reduced_mass_kg));
}

double contact_duration_s(double k_kg_s2, double reduced_mass_kg, double restitution) {
  const double xi = damping_ratio(k_kg_s2, reduced_mass_kg, restitution);
  // Schwartz et al. 2012 eq. 36–38
  return pi * std::sqrt(reduced_mass_kg / (k_kg_s2 * (1.0 - xi * xi)));
}

}  // namespace tidepile::dem
