#include "tidepile/granular/rough_floor.hpp"

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

namespace tidepile::granular {

namespace {

using Vec2 = Eigen::Vector2d;

/// Uniform grid of placed disks for the overlap test (cell = 2 r_max: any overlap is within one cell).
class DiskGrid {
 public:
  explicit DiskGrid(double cell_m) : cell_m_(cell_m) {}
  void insert(int index, const Vec2& c) { cells_[key(cell_of(c.x()), cell_of(c.y()))].push_back(index); }
  /// True if a disk of radius r at p overlaps a placed disk (beyond a round-off tolerance).
  [[nodiscard]] bool overlaps(const Vec2& p, double r, const std::vector<Vec2>& centres,
                              const std::vector<double>& radii) const {
    const long cx = cell_of(p.x()), cy = cell_of(p.y());
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (const int k : it->second) {
          const double contact = radii[static_cast<std::size_t>(k)] + r;
          if ((centres[static_cast<std::size_t>(k)] - p).squaredNorm() < contact * contact * (1.0 - 1e-12)) return true;
        }
      }
    return false;
  }
  template <class Visit>
  void for_each_near(const Vec2& p, const Visit& visit) const {
    const long cx = cell_of(p.x()), cy = cell_of(p.y());
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find(key(cx + dx, cy + dy));
        if (it != cells_.end())
          for (const int k : it->second) visit(k);
      }
  }

 private:
  [[nodiscard]] long cell_of(double x) const { return static_cast<long>(std::floor(x / cell_m_)); }
  static long long key(long x, long y) { return (static_cast<long long>(x) << 32) ^ (y & 0xffffffffLL); }
  double cell_m_;
  std::unordered_map<long long, std::vector<int>> cells_;
};

/// The two centres at distance s_i + r from c_i and s_j + r from c_j (circle intersection), if any.
int touching_sites(const Vec2& ci, double si, const Vec2& cj, double sj, double r, Vec2 sites[2]) {
  const Vec2 d = cj - ci;
  const double dist = d.norm();
  const double a = si + r, b = sj + r;
  if (dist >= a + b || dist <= std::abs(a - b) || dist == 0.0) return 0;
  const double along = (a * a - b * b + dist * dist) / (2.0 * dist);
  const double across = std::sqrt(std::max(0.0, a * a - along * along));
  const Vec2 u = d / dist, v(-u.y(), u.x());
  sites[0] = ci + along * u + across * v;
  sites[1] = ci + along * u - across * v;
  return 2;
}

struct Packing {
  std::vector<Vec2> centre;
  std::vector<double> radius;
  std::vector<std::pair<int, int>> open_pairs;  ///< pairs that may still hold a disk between them
  DiskGrid grid;
  double radius_min = 0, radius_max = 0;

  void place(const Vec2& c, double r) {
    const int k = static_cast<int>(centre.size());
    grid.for_each_near(c, [&](int j) {
      if ((centre[static_cast<std::size_t>(j)] - c).norm() < radius[static_cast<std::size_t>(j)] + r + 2 * radius_max)
        open_pairs.emplace_back(j, k);
    });
    centre.push_back(c);
    radius.push_back(r);
    grid.insert(k, c);
  }
  [[nodiscard]] bool free_site(const Vec2& p, double r) const { return !grid.overlaps(p, r, centre, radius); }

  /// The feasible site nearest the origin for radius r. Pairs with no room left even for the
  /// smallest radius are retired (placing more disks only takes room away, so they stay closed).
  std::optional<Vec2> nearest_site(double r) {
    std::optional<Vec2> best;
    double best_norm = std::numeric_limits<double>::infinity();
    std::size_t kept = 0;
    for (std::size_t pair = 0; pair < open_pairs.size(); ++pair) {
      const auto ui = static_cast<std::size_t>(open_pairs[pair].first);
      const auto uj = static_cast<std::size_t>(open_pairs[pair].second);
      Vec2 sites[2];
      const int n = touching_sites(centre[ui], radius[ui], centre[uj], radius[uj], r, sites);
      bool room = false;
      for (int s = 0; s < n; ++s) {
        if (!free_site(sites[s], r)) continue;
        room = true;
        if (sites[s].norm() < best_norm) {
          best_norm = sites[s].norm();
          best = sites[s];
        }
      }
      if (!room) {
        Vec2 small[2];
        const int m = touching_sites(centre[ui], radius[ui], centre[uj], radius[uj], radius_min, small);
        for (int s = 0; s < m && !room; ++s) room = free_site(small[s], radius_min);
      }
      if (room) open_pairs[kept++] = open_pairs[pair];
    }
    open_pairs.resize(kept);
    return best;
  }
};

}  // namespace

RoughFloor build_rough_floor(double disk_radius_m, double radius_min_m, double radius_max_m,
                             const std::function<double()>& next_radius) {
  Packing packing{{}, {}, {}, DiskGrid(2.0 * radius_max_m), radius_min_m, radius_max_m};
  const double first = next_radius();
  const double second = next_radius();
  if (first > disk_radius_m) return {{}, {}, disk_radius_m, 0.0};
  packing.place(Vec2::Zero(), first);
  if (first + 2.0 * second <= disk_radius_m) packing.place(Vec2(first + second, 0.0), second);
  for (double r = next_radius();; r = next_radius()) {
    const std::optional<Vec2> site = packing.nearest_site(r);
    if (!site || site->norm() > disk_radius_m - r) break;
    packing.place(*site, r);
  }
  RoughFloor floor;
  floor.disk_radius_m = disk_radius_m;
  double covered = 0;
  for (std::size_t k = 0; k < packing.centre.size(); ++k) {
    const double r = packing.radius[k];
    floor.centre_m.emplace_back(packing.centre[k].x(), packing.centre[k].y(), r);
    floor.radius_m.push_back(r);
    covered += r * r;
  }
  floor.coverage = covered / (disk_radius_m * disk_radius_m);
  return floor;
}

double RoughFloor::mean_top_m() const {
  double sum = 0;
  for (const double r : radius_m) sum += 2.0 * r;
  return radius_m.empty() ? 0.0 : sum / static_cast<double>(radius_m.size());
}

}  // namespace tidepile::granular
