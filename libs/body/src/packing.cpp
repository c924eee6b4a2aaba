#include "tidepile/body/packing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "tidepile/core/error.hpp"
#include "tidepile/core/rng.hpp"

namespace tidepile::body {

Lattice lattice_from_name(const std::string& name) {
  if (name == "hcp") return Lattice::hcp;
  if (name == "fcc") return Lattice::fcc;
  throw InputError(InputProblem{"parameters", "lattice", name, "hcp or fcc"});
}

std::string to_string(Lattice lattice) { return lattice == Lattice::hcp ? "hcp" : "fcc"; }

Placement placement_from_name(const std::string& name) {
  if (name == "symmetric") return Placement::symmetric;
  if (name == "searched") return Placement::searched;
  throw InputError(InputProblem{"parameters", "placement", name, "symmetric or searched"});
}

std::string to_string(Placement placement) { return placement == Placement::symmetric ? "symmetric" : "searched"; }

SphereSet lattice_fill(const Ellipsoid& shape, Lattice lattice, double radius_m, const Vec3& offset) {
  // Close-packed layers of triangular lattices, stacked ABAB (hcp) or ABCABC (fcc); each
  // stacking step shifts the layer by (d/2, d/(2√3)) (e.g. Conway & Sloane, ch. 1).
  const double d = 2.0 * radius_m;
  const double row = d * std::sqrt(3.0) / 2.0;
  const double layer = d * std::sqrt(2.0 / 3.0);
  const Vec3 shift(offset.x() * d, offset.y() * row, offset.z() * layer);
  const Vec3 half = shape.semi_axes_m;
  const int nk = static_cast<int>(std::ceil(half.z() / layer)) + 2;
  const int nj = static_cast<int>(std::ceil(half.y() / row)) + 3;
  const int ni = static_cast<int>(std::ceil(half.x() / d)) + nj + 3;
  const int period = lattice == Lattice::hcp ? 2 : 3;
  std::vector<Vec3> kept;
  for (int k = -nk; k <= nk; ++k) {
    const int stack = ((k % period) + period) % period;
    for (int j = -nj; j <= nj; ++j) {
      for (int i = -ni; i <= ni; ++i) {
        const Vec3 p(d * (i + 0.5 * j + 0.5 * stack), row * j + stack * d / (2.0 * std::sqrt(3.0)), layer * k);
        const Vec3 q = p + shift;
        if (shape.contains(q)) kept.push_back(q);
      }
    }
  }
  SphereSet set{MatN3(static_cast<Eigen::Index>(kept.size()), 3),
                VecX::Constant(static_cast<Eigen::Index>(kept.size()), radius_m)};
  for (std::size_t n = 0; n < kept.size(); ++n) set.centre_m.row(static_cast<Eigen::Index>(n)) = kept[n].transpose();
  return set;
}

SphereSet symmetric_fcc_fill(const Ellipsoid& shape, double radius_m, bool hole_at_centre) {
  // fcc = the points of the cubic grid of spacing a/2 whose indices sum to an even number, with
  // nearest neighbours a/√2 = 2·radius apart (e.g. Conway & Sloane, ch. 1, the D₃ lattice).
  const double step = 2.0 * radius_m / std::sqrt(2.0);
  const Eigen::Vector3i n = (shape.semi_axes_m / step).array().ceil().cast<int>();
  const int parity = hole_at_centre ? 1 : 0;
  std::vector<Vec3> kept;
  for (int k = -n.z(); k <= n.z(); ++k)
    for (int j = -n.y(); j <= n.y(); ++j)
      for (int i = -n.x(); i <= n.x(); ++i) {
        if (((i + j + k) % 2 + 2) % 2 != parity) continue;
        const Vec3 q(step * i, step * j, step * k);  // exact mirror images: ±i give ±(step·i) to the bit
        if (shape.contains(q)) kept.push_back(q);
      }
  SphereSet set{MatN3(static_cast<Eigen::Index>(kept.size()), 3),
                VecX::Constant(static_cast<Eigen::Index>(kept.size()), radius_m)};
  for (std::size_t m = 0; m < kept.size(); ++m) set.centre_m.row(static_cast<Eigen::Index>(m)) = kept[m].transpose();
  return set;
}

LatticeFill lattice_fill_to_count(const Ellipsoid& shape, Lattice lattice, long long target_count,
                                  Placement placement) {
  if (target_count < 1)
    throw InputError(InputProblem{"parameters", "sphere_count", std::to_string(target_count), "at least 1"});
  if (placement == Placement::symmetric && lattice != Lattice::fcc)
    throw InputError(InputProblem{"parameters", "lattice", to_string(lattice),
                                  "fcc with placement=symmetric (hcp has no three perpendicular mirror planes; "
                                  "use placement=searched for hcp)"});
  // Close packing fills π/√18 ≈ 74% of space.
  const double filling = M_PI / std::sqrt(18.0);
  const double radius0 = std::cbrt(filling * shape.volume_m3() / (4.0 / 3.0 * M_PI * target_count));
  LatticeFill best;
  long long best_miss = std::numeric_limits<long long>::max();
  // The symmetric fill has 2 placements to the searched one's 64, and its count moves in steps of
  // up to 8 (mirror images): a finer radius scan for the same cost.
  const int refine = placement == Placement::symmetric ? 10 : 1;
  const int steps = 60 * refine;
  for (int s = steps; s >= -steps; --s) {  // larger radii first: ties keep the larger radius
    const double radius = radius0 * (1.0 + 0.001 / refine * s);
    const int offsets = placement == Placement::symmetric ? 2 : 64;
    for (int o = 0; o < offsets; ++o) {
      const Vec3 offset = placement == Placement::symmetric
                              ? Vec3::Constant(0.5 * o)
                              : Vec3(0.25 * (o & 3), 0.25 * ((o >> 2) & 3), 0.25 * ((o >> 4) & 3));
      SphereSet fill = placement == Placement::symmetric ? symmetric_fcc_fill(shape, radius, o == 1)
                                                         : lattice_fill(shape, lattice, radius, offset);
      const long long miss = std::llabs(fill.size() - target_count);
      if (miss < best_miss) {
        best_miss = miss;
        best = LatticeFill{std::move(fill), radius, offset, target_count};
        if (miss == 0) return best;  // the largest radius that hits the count exactly
      }
    }
  }
  return best;
}

namespace {

/// Uniform grid of cells of a fixed size over sphere centres, for overlap queries.
class CellGrid {
 public:
  explicit CellGrid(double cell_m) : cell_(cell_m) {}
  void clear() { cells_.clear(); }
  void insert(const Vec3& p, int index) { cells_[key(cell_of(p))].push_back(index); }
  template <class Visit>
  void for_neighbours(const Vec3& p, Visit&& visit) const {
    const Eigen::Vector3i c = cell_of(p);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (int j : it->second) visit(j);
        }
  }

 private:
  [[nodiscard]] Eigen::Vector3i cell_of(const Vec3& p) const { return (p / cell_).array().floor().cast<int>(); }
  static long long key(const Eigen::Vector3i& c) {
    return ((static_cast<long long>(c.x()) + 1024) << 22) | ((static_cast<long long>(c.y()) + 1024) << 11) |
           (static_cast<long long>(c.z()) + 1024);
  }
  double cell_;
  std::unordered_map<long long, std::vector<int>> cells_;
};

Vec3 random_point_inside(const Ellipsoid& shape, Rng& rng) {
  const Vec3& h = shape.semi_axes_m;
  while (true) {
    const Vec3 p(rng.uniform(-h.x(), h.x()), rng.uniform(-h.y(), h.y()), rng.uniform(-h.z(), h.z()));
    if (shape.contains(p)) return p;
  }
}

/// Pushes apart every overlapping pair once (Gauss–Seidel order, index order, so deterministic),
/// each partner moving in inverse proportion to its volume; returns the largest overlap seen.
double relaxation_pass(const Ellipsoid& shape, std::vector<Vec3>& c, const std::vector<double>& r, CellGrid& grid) {
  grid.clear();
  for (std::size_t i = 0; i < c.size(); ++i) grid.insert(c[i], static_cast<int>(i));
  double worst = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    grid.for_neighbours(c[i], [&](int jj) {
      const auto j = static_cast<std::size_t>(jj);
      if (j <= i) return;
      const Vec3 delta = c[j] - c[i];
      const double dist = delta.norm();
      const double overlap = r[i] + r[j] - dist;
      if (overlap <= 0) return;
      worst = std::max(worst, overlap);
      // 1% extra separation, and at least 1e-9 of the radii, so that pairs leave contact for good
      // even when the overlap is at the round-off of the positions.
      const Vec3 dir = dist > 0 ? Vec3(delta / dist) : Vec3::UnitX();
      const double vi = r[i] * r[i] * r[i], vj = r[j] * r[j] * r[j];
      const double push = 1.01 * overlap + 1e-9 * (r[i] + r[j]);
      c[i] -= dir * push * vj / (vi + vj);
      c[j] += dir * push * vi / (vi + vj);
    });
  }
  for (auto& p : c) {
    const double level = shape.level(p);
    if (level > 1.0) p /= std::sqrt(level) * (1.0 + 1e-12);
  }
  return worst;
}

}  // namespace

SphereSet random_packing(const Ellipsoid& shape, const std::vector<SphereSpecies>& species, std::uint64_t seed,
                         RandomPackingReport* report, int placement_attempts, long long max_passes) {
  std::vector<SphereSpecies> sorted = species;
  std::stable_sort(sorted.begin(), sorted.end(), [](auto& a, auto& b) { return a.radius_m > b.radius_m; });
  if (sorted.empty() || sorted.front().radius_m <= 0)
    throw InputError(InputProblem{"parameters", "radii", "none or non-positive", "positive sphere radii"});
  const double r_max = sorted.front().radius_m;
  // Placed at low density in an inflated copy of the ellipsoid, then compressed affinely to the
  // true one with overlaps relaxed at each stage (a numerical analogue of a gentle collapse:
  // it keeps the packing homogeneous where pushing against a fixed wall would jam its surface).
  double inflation = 1.3;
  Ellipsoid container{shape.semi_axes_m * inflation};
  std::vector<Vec3> centres;
  std::vector<double> radii;
  Rng rng(seed);
  CellGrid grid(2.0 * r_max);
  for (const auto& sp : sorted) {
    for (long long n = 0; n < sp.count; ++n) {
      Vec3 candidate = random_point_inside(container, rng);
      for (int attempt = 1; attempt < placement_attempts; ++attempt) {
        bool free = true;
        grid.for_neighbours(candidate, [&](int j) {
          free = free && (centres[static_cast<std::size_t>(j)] - candidate).norm() >=
                             sp.radius_m + radii[static_cast<std::size_t>(j)];
        });
        if (free) break;
        candidate = random_point_inside(container, rng);
      }
      grid.insert(candidate, static_cast<int>(centres.size()));
      centres.push_back(candidate);
      radii.push_back(sp.radius_m);
    }
  }
  long long passes = 0;
  const auto relax = [&](long long limit) {
    for (long long k = 0; k < limit; ++k, ++passes) {
      if (passes >= max_passes)
        throw NumericalError(fmt::format(
            "random packing: spheres still overlap after {} relaxation passes; the species fill the ellipsoid too "
            "densely (reduce the counts or radii)",
            max_passes));
      if (relaxation_pass(container, centres, radii, grid) == 0) return;
    }
  };
  while (inflation > 1.0) {
    const double next = std::max(1.0, inflation - 0.005);
    for (auto& p : centres) p *= next / inflation;
    inflation = next;
    container = Ellipsoid{shape.semi_axes_m * inflation};
    relax(inflation > 1.0 ? 20 : max_passes);
  }
  SphereSet set{MatN3(static_cast<Eigen::Index>(centres.size()), 3), VecX(static_cast<Eigen::Index>(centres.size()))};
  for (std::size_t n = 0; n < centres.size(); ++n) {
    set.centre_m.row(static_cast<Eigen::Index>(n)) = centres[n].transpose();
    set.radius_m(static_cast<Eigen::Index>(n)) = radii[n];
  }
  if (report != nullptr) *report = RandomPackingReport{passes, smallest_gap_m(set)};
  return set;
}

double smallest_gap_m(const SphereSet& s) {
  double gap = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < s.size(); ++i)
    for (Eigen::Index j = i + 1; j < s.size(); ++j)
      gap = std::min(gap, (s.centre_m.row(i) - s.centre_m.row(j)).norm() - s.radius_m(i) - s.radius_m(j));
  return gap;
}

}  // namespace tidepile::body
