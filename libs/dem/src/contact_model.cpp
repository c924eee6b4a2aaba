#include "tidepile/dem/contact_model.hpp"

#include "tidepile/dem/contact_params.hpp"

namespace tidepile::dem {

PairMaterial mix_materials(const Material& a, const Material& b) {
  const auto mean = [](double x, double y) { return 0.5 * (x + y); };
  PairMaterial m;
  m.k_n_kg_s2 = mean(a.k_n_kg_s2, b.k_n_kg_s2);
  m.k_t_kg_s2 = mean(a.k_t_kg_s2, b.k_t_kg_s2);
  m.mu_s = mean(a.mu_s, b.mu_s);
  m.mu_r = mean(a.mu_r, b.mu_r);
  m.mu_t = mean(a.mu_t, b.mu_t);
  // C = factor · sqrt(μ): evaluate eq. 15 at μ = 1 kg
  m.damping_n_per_sqrt_kg = damping_coefficient_kg_s(m.k_n_kg_s2, 1.0, mean(a.eps_n, b.eps_n));
  m.damping_t_per_sqrt_kg = m.k_t_kg_s2 > 0 ? damping_coefficient_kg_s(m.k_t_kg_s2, 1.0, mean(a.eps_t, b.eps_t)) : 0.0;
  return m;
}

}  // namespace tidepile::dem
