#include "tidepile/dem/material.hpp"

#include "tidepile/core/error.hpp"

namespace tidepile::dem {

const std::vector<Material>& named_materials() {
  // Paper Table 1 (Yu et al. 2014), k in kg/s²; μ_t is implicitly zero in the paper.
  static const std::vector<Material> table = {
      {"gravel", 1.31, 3.0, 0.0, 0.55, 0.55, 83.3, 23.8},
      {"glass_beads", 0.43, 0.1, 0.0, 0.95, 1.0, 83.3, 23.8},
      {"smooth", 0.0, 0.0, 0.0, 0.95, 1.0, 83.3, 23.8},
  };
  return table;
}

const Material& material_by_name(const std::string& name) {
  std::string names;
  for (const auto& m : named_materials()) {
    if (m.name == name) return m;
    names += (names.empty() ? "" : ", ") + m.name;
  }
  throw InputError(InputProblem{"", "material", "'" + name + "'", "one of " + names});
}

}  // namespace tidepile::dem
