#pragma once
#include <string>
#include <vector>

namespace tidepile::dem {

/// Soft-sphere material (paper Table 1; SPEC §3). Stiffnesses in kg/s² (= N/m).
struct Material {
  std::string name;
  double mu_s = 0;       ///< static (sliding) friction coefficient
  double mu_r = 0;       ///< rolling friction coefficient
  double mu_t = 0;       ///< twisting friction coefficient
  double eps_n = 1;      ///< normal coefficient of restitution
  double eps_t = 1;      ///< tangential coefficient of restitution
  double k_n_kg_s2 = 0;  ///< normal spring constant
  double k_t_kg_s2 = 0;  ///< tangential spring constant
};

/// The named materials of SPEC §3 (gravel, glass_beads, smooth), in the one table they live in.
const std::vector<Material>& named_materials();
/// Throws InputError (with the list of names) for an unknown name.
const Material& material_by_name(const std::string& name);

}  // namespace tidepile::dem
