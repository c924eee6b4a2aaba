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

/// Where the lattice sits in the ellipsoid.
/// - symmetric: fcc with its cube axes along x, y, z and a lattice point (or an octahedral hole) at
///   the centre, so the model is mirror-symmetric about the three principal planes: a sphere centre
///   lies on each axis under each pole, the centre of mass is at the origin by symmetry, and the
///   field of the spheres at a pole is along the axis (the poles are level, as the paper's are, §3.2).
///   hcp has no three perpendicular mirror planes through one point (its space group P6₃/mmc has
///   no site of mmm symmetry), so it cannot be placed symmetrically.
/// - searched: the stacking of `lattice` along z at one of 64 offsets, the one whose count is closest.
enum class Placement { symmetric, searched };
Placement placement_from_name(const std::string& name);  ///< "symmetric" or "searched"; InputError otherwise
std::string to_string(Placement placement);

/// Equal spheres of `radius_m` on the fcc lattice in its cubic orientation, nearest neighbours
/// 2·radius apart, centres inside `shape`: the points (i, j, k)·d/√2 with i + j + k even (a lattice
/// point at the centre, `hole_at_centre` false) or odd (an octahedral hole at the centre).
SphereSet symmetric_fcc_fill(const Ellipsoid& shape, double radius_m, bool hole_at_centre);

/// Searches sphere radius (±6% in steps of 0.1%, 0.01% for `symmetric`, around the value that
/// fills 74% of the volume with `target_count` spheres, largest first) and, for `searched`, the lattice offset (each
/// fraction 0, 1/4, 1/2 or 3/4) or, for `symmetric`, the two centres, for the fill whose count is
/// closest to `target_count`; ties go to the larger radius, then the first offset.
/// `symmetric` needs Lattice::fcc (InputError otherwise). The symmetric fill's `offset` is
/// (0, 0, 0) for a lattice point at the centre and (½, ½, ½) for a hole.
LatticeFill lattice_fill_to_count(const Ellipsoid& shape, Lattice lattice, long long target_count,
                                  Placement placement = Placement::searched);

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
