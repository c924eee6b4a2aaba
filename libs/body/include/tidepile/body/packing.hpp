#pragma once
// Sphere packings bounded by an ellipsoid: close-packed lattices and seeded random bimodal packings.
// "Bounded by" means every sphere centre lies inside the ellipsoid (as pkdgrav's rubble-pile
// generators do); the spheres' outer halves may reach one radius beyond the surface.
#include <cstdint>
#include <string>
#include <vector>

#include "tidepile/body/ellipsoid.hpp"
#include "tidepile/core/vec.hpp"

namespace tidepile::body {

struct SphereSet {
  MatN3 centre_m;  ///< one row per sphere
  VecX radius_m;
  [[nodiscard]] long long size() const { return centre_m.rows(); }
};

enum class Lattice { hcp, fcc };
Lattice lattice_from_name(const std::string& name);  ///< "hcp" or "fcc"; InputError otherwise
std::string to_string(Lattice lattice);

/// Equal spheres of `radius_m` on a close-packed lattice (nearest neighbours 2·radius apart),
/// shifted by `offset` (fractions of the lattice cell along x, y, z), centres inside `shape`.
SphereSet lattice_fill(const Ellipsoid& shape, Lattice lattice, double radius_m, const Vec3& offset);

struct LatticeFill {
  SphereSet spheres;
  double radius_m = 0;
  Vec3 offset = Vec3::Zero();
  long long target_count = 0;
};

/// Searches sphere radius (±6% in steps of 0.1% around the value that fills 74% of the volume
/// with `target_count` spheres, largest first) and lattice offset
/// (each fraction 0, 1/4, 1/2 or 3/4) for the fill whose count is closest to `target_count`;
/// ties go to the larger radius, then the first offset.
LatticeFill lattice_fill_to_count(const Ellipsoid& shape, Lattice lattice, long long target_count);

/// One population of a polydisperse packing.
struct SphereSpecies {
  double radius_m;
  long long count;
};

struct RandomPackingReport {
  long long relaxation_passes = 0;
  double smallest_gap_m = 0;  ///< min over pairs of |c_i − c_j| − r_i − r_j (≥ 0: no overlap)
};

/// Random non-overlapping packing of the species (biggest first) with centres inside `shape`:
/// random sequential placement (overlaps rejected, up to `placement_attempts` tries per sphere)
/// in the ellipsoid inflated by 1.3, then affine compression to `shape` in steps of 0.005 with
/// collective rearrangement (overlapping pairs pushed apart, centres pulled back inside) at each
/// step, until no pair overlaps. Deterministic for a seed. NumericalError if it cannot relax.
SphereSet random_packing(const Ellipsoid& shape, const std::vector<SphereSpecies>& species, std::uint64_t seed,
                         RandomPackingReport* report = nullptr, int placement_attempts = 200,
                         long long max_passes = 20000);

/// min over pairs of |c_i − c_j| − r_i − r_j (brute force over pairs; +inf for fewer than 2).
double smallest_gap_m(const SphereSet& spheres);

}  // namespace tidepile::body
