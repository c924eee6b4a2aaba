// Free spins (grain_sleep.hpp): the spins no contact of a scene acts on or feels.
#include <tuple>

#include "bins.hpp"
#include "tidepile/dem/contact_model.hpp"
#include "tidepile/dem/grain_sleep.hpp"

namespace tidepile::dem {

namespace {

using Index = std::size_t;

/// What the contacts a grain has so far leave of its spin free: all of it, the part along the one
/// frictional contact's normal, or nothing.
class FreeAxis {
 public:
  /// A contact with unit normal n whose friction acts across it (sliding or rolling) and along it
  /// (twisting).
  void add(const Vec3& n, bool across, bool along) {
    if (along || (across && frictional_)) none_ = true;
    if (across && !frictional_) {
      frictional_ = true;
      normal_ = n;
    }
  }
  [[nodiscard]] Vec3 of(const Vec3& spin) const {
    if (none_) return Vec3::Zero();
    return frictional_ ? Vec3(spin.dot(normal_) * normal_) : spin;
  }

 private:
  bool frictional_ = false, none_ = false;
  Vec3 normal_ = Vec3::Zero();
};

/// Adds to `axis` the contact of a sphere at x of radius r with a body whose surface point nearest
/// to x is `nearest` (a sphere's or a wall's), when the sphere reaches it.
void add_contact(FreeAxis& axis, const Vec3& x, double r, const Vec3& nearest, const Material& a, const Material& b) {
  const Vec3 d = nearest - x;
  const double distance = d.norm();
  if (!(distance < r) || distance == 0) return;
  const PairMaterial m = mix_materials(a, b);
  axis.add(d / distance, m.mu_s > 0 || m.mu_r > 0, m.mu_t > 0);
}

}  // namespace

std::vector<Vec3> free_spins(const Simulation& scene) {
  const Particles& p = scene.particles();
  const std::vector<Material>& materials = scene.materials();
  const auto material = [&](int index) -> const Material& { return materials[static_cast<Index>(index)]; };
  std::vector<Vec3> free(p.size(), Vec3::Zero());
  const detail::Bins bins(p, 2.0 * detail::largest_radius_m(p, false));
  for (Index i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    FreeAxis axis;
    const Vec3& x = p.position_m[i];
    const Material& own = material(p.material[i]);
    bins.around(x, [&](Index j) {
      const Vec3 apart = x - p.position_m[j];
      if (j != i && apart.squaredNorm() > 0)
        add_contact(axis, x, p.radius_m[i], p.position_m[j] + p.radius_m[j] * apart.normalized(), own,
                    material(p.material[j]));
    });
    const auto add_walls = [&](const auto& walls) {
      for (const auto& wall : walls)
        add_contact(axis, x, p.radius_m[i], wall.closest_point(x), own, material(wall.material));
    };
    std::apply([&](const auto&... of_type) { (add_walls(of_type), ...); }, scene.walls().walls);
    free[i] = axis.of(p.spin_rad_s[i]);
  }
  return free;
}

}  // namespace tidepile::dem
