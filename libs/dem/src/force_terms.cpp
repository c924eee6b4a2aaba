#include "tidepile/dem/force_terms.hpp"

#include "tidepile/core/error.hpp"

namespace tidepile::dem {

void UniformGravity::add_forces(const ForceContext& context, std::span<Vec3> force_N) const {
  for (const int i : context.moving) {
    force_N[static_cast<std::size_t>(i)] += context.mass_kg[static_cast<std::size_t>(i)] * acceleration_m_s2_;
  }
}

std::unique_ptr<ForceTerm> make_force_term(const std::string& name, const Vec3& vector_parameter) {
  if (name == "uniform_gravity") return std::make_unique<UniformGravity>(vector_parameter);
  throw InputError(InputProblem{"", "force_term", "'" + name + "'", "uniform_gravity"});
}

}  // namespace tidepile::dem
