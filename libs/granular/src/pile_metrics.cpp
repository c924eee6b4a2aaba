#include "tidepile/granular/pile_metrics.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

namespace tidepile::granular {

namespace {

struct Contacts {
  double coordination = 0;
  double max_overlap_fraction = 0;
};

/// Particles binned in cubes of side 2 r_max: every sphere that can touch a point or a grain lies in
/// the 27 cubes around it.
class Cells {
 public:
  Cells(const dem::Particles& p, double r_max_m, const std::function<bool(std::size_t)>& take)
      : cell_m_(2.0 * r_max_m) {
    for (std::size_t i = 0; i < p.size(); ++i)
      if (take(i)) cells_[key(cell_of(p.position_m[i]))].push_back(i);
  }
  /// Calls visit(j) for the particles near x until it returns true; true if one did.
  template <class F>
  bool any_near(const Vec3& x, F&& visit) const {
    const Eigen::Vector3i c = cell_of(x);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const std::size_t j : it->second)
            if (visit(j)) return true;
        }
    return false;
  }

 private:
  [[nodiscard]] Eigen::Vector3i cell_of(const Vec3& x) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(x.x() / cell_m_)), static_cast<int>(std::floor(x.y() / cell_m_)),
                           static_cast<int>(std::floor(x.z() / cell_m_)));
  }
  static long long key(const Eigen::Vector3i& c) {
    return (static_cast<long long>(c.x()) * 1000003LL + c.y()) * 1000033LL + c.z();
  }
  double cell_m_;
  std::unordered_map<long long, std::vector<std::size_t>> cells_;
};

/// Contacts from exact distances on a cell grid (cell = 2 r_max): pairs with at least one free grain.
Contacts count_contacts(const dem::Particles& p, std::size_t free_count) {
  const Cells cells(p, *std::max_element(p.radius_m.begin(), p.radius_m.end()), [](std::size_t) { return true; });
  Contacts out;
  long long ends = 0;  // contact ends on free grains
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.fixed[i]) {
      const double plane_overlap = p.radius_m[i] - p.position_m[i].z();
      if (plane_overlap > 0) {
        ++ends;
        out.max_overlap_fraction = std::max(out.max_overlap_fraction, plane_overlap / p.radius_m[i]);
      }
    }
    cells.any_near(p.position_m[i], [&](std::size_t j) {
      if (j <= i || (p.fixed[i] && p.fixed[j])) return false;
      const double overlap = p.radius_m[i] + p.radius_m[j] - (p.position_m[j] - p.position_m[i]).norm();
      if (overlap <= 0) return false;
      ends += (p.fixed[i] ? 0 : 1) + (p.fixed[j] ? 0 : 1);
      out.max_overlap_fraction = std::max(out.max_overlap_fraction, overlap / std::min(p.radius_m[i], p.radius_m[j]));
      return false;
    });
  }
  out.coordination = free_count == 0 ? 0.0 : static_cast<double>(ends) / static_cast<double>(free_count);
  return out;
}

/// The van der Corput radical inverse of k in the base: k's digits mirrored about the point.
double radical_inverse(long long k, int base) {
  double inverse = 0, scale = 1.0 / base;
  for (; k > 0; k /= base, scale /= base) inverse += static_cast<double>(k % base) * scale;
  return inverse;
}

/// A grain is on the surface when the vertical ray up from its centre meets no other free grain.
std::vector<std::size_t> surface_grains(const dem::Particles& p, const std::vector<std::size_t>& free) {
  std::vector<std::size_t> surface;
  for (const std::size_t i : free) {
    bool covered = false;
    for (const std::size_t j : free) {
      if (j == i || p.position_m[j].z() <= p.position_m[i].z()) continue;
      const double dx = p.position_m[j].x() - p.position_m[i].x(), dy = p.position_m[j].y() - p.position_m[i].y();
      if (dx * dx + dy * dy < p.radius_m[j] * p.radius_m[j]) {
        covered = true;
        break;
      }
    }
    if (!covered) surface.push_back(i);
  }
  return surface;
}

}  // namespace

PileMetrics measure_pile(const dem::Particles& p, double floor_top_m, ConeFitBand band) {
  PileMetrics m;
  std::vector<std::size_t> free;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) free.push_back(i);
  if (free.empty()) return m;
  for (const std::size_t i : free) {
    m.axis_x_m += p.position_m[i].x() / static_cast<double>(free.size());
    m.axis_y_m += p.position_m[i].y() / static_cast<double>(free.size());
  }
  const auto rho = [&](std::size_t i) {
    return std::hypot(p.position_m[i].x() - m.axis_x_m, p.position_m[i].y() - m.axis_y_m);
  };
  const auto top = [&](std::size_t i) { return p.position_m[i].z() + p.radius_m[i] - floor_top_m; };

  std::vector<double> reach;
  m.min_bottom_height_m = std::numeric_limits<double>::infinity();
  for (const std::size_t i : free) {
    m.height_m = std::max(m.height_m, top(i));
    reach.push_back(rho(i) + p.radius_m[i]);
    m.min_bottom_height_m = std::min(m.min_bottom_height_m, p.position_m[i].z() - p.radius_m[i]);
    m.max_distance_from_centre_m =
        std::max(m.max_distance_from_centre_m, std::hypot(p.position_m[i].x(), p.position_m[i].y()));
  }
  std::sort(reach.begin(), reach.end());
  m.base_radius_m = reach[static_cast<std::size_t>(0.95 * static_cast<double>(reach.size() - 1))];

  // Least-squares line top = c0 + c1 rho through the surface grains of the band; θ_S = atan(-c1).
  const std::vector<std::size_t> surface = surface_grains(p, free);
  m.surface_grains = surface.size();
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  std::vector<std::pair<double, double>> points;
  for (const std::size_t i : surface) {
    const double h = top(i);
    if (h < band.low * m.height_m || h > band.high * m.height_m) continue;
    points.emplace_back(rho(i), h);
    n += 1;
    sx += rho(i);
    sy += h;
    sxx += rho(i) * rho(i);
    sxy += rho(i) * h;
  }
  m.fitted_grains = points.size();
  const double sxx_centred = sxx - sx * sx / n;
  if (points.size() >= 3 && sxx_centred > 0) {
    const double c1 = (sxy - sx * sy / n) / sxx_centred;
    const double c0 = (sy - c1 * sx) / n;
    double residual2 = 0;
    for (const auto& [x, y] : points) residual2 += (y - c0 - c1 * x) * (y - c0 - c1 * x);
    m.cone_fit_rms_m = std::sqrt(residual2 / n);
    m.slope_angle_rad = std::atan(-c1);
    // Standard error of a least-squares slope: sqrt(s² / Σ(x - x̄)²), s² = Σ residual² / (n - 2).
    const double slope_se = std::sqrt(residual2 / (n - 2.0) / sxx_centred);
    m.slope_angle_stderr_rad = slope_se / (1.0 + c1 * c1);
    m.cone_base_radius_m = c1 < 0 ? -c0 / c1 : 0.0;
  }
  const Contacts contacts = count_contacts(p, free.size());
  m.coordination_number = contacts.coordination;
  m.max_overlap_fraction = contacts.max_overlap_fraction;
  return m;
}

double solid_fraction(const dem::Particles& p, const Vec3& low_m, const Vec3& high_m, double spacing_m,
                      const std::function<bool(const Vec3&)>& inside) {
  double r_max = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) r_max = std::max(r_max, p.radius_m[i]);
  const Cells cells(p, r_max, [&](std::size_t i) { return !p.fixed[i]; });
  const auto in_a_grain = [&](const Vec3& x) {
    return cells.any_near(
        x, [&](std::size_t j) { return (x - p.position_m[j]).squaredNorm() < p.radius_m[j] * p.radius_m[j]; });
  };
  // Halton points (bases 2, 3, 5), one per spacing³: a regular grid aliases with a regular packing
  const Vec3 extent = high_m - low_m;
  const auto count = static_cast<long long>(std::ceil(extent.prod() / std::pow(spacing_m, 3)));
  long long points = 0, solid = 0;
  for (long long k = 1; k <= count; ++k) {
    const Vec3 x =
        low_m + Vec3(radical_inverse(k, 2), radical_inverse(k, 3), radical_inverse(k, 5)).cwiseProduct(extent);
    if (!inside(x)) continue;
    ++points;
    solid += in_a_grain(x) ? 1 : 0;
  }
  return points == 0 ? std::numeric_limits<double>::quiet_NaN()
                     : static_cast<double>(solid) / static_cast<double>(points);
}

double core_solid_fraction(const dem::Particles& p, const PileMetrics& m, double floor_top_m) {
  double r_min = std::numeric_limits<double>::infinity(), r_max = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.fixed[i]) r_min = std::min(r_min, p.radius_m[i]), r_max = std::max(r_max, p.radius_m[i]);
  if (!(m.cone_base_radius_m > 0) || !(m.slope_angle_rad > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double core_radius = 0.5 * m.cone_base_radius_m, depth = 2.0 * r_max;
  const double bottom = floor_top_m + depth;
  const double tan_theta = std::tan(m.slope_angle_rad);
  const double apex_height = tan_theta * m.cone_base_radius_m;  // the fitted cone on the axis
  // below the cone surface by `depth` along its normal: depth / cos(θ) along the vertical
  const double top_on_axis = floor_top_m + apex_height - depth / std::cos(m.slope_angle_rad);
  const auto inside = [&](const Vec3& x) {
    const double rho = std::hypot(x.x() - m.axis_x_m, x.y() - m.axis_y_m);
    return rho <= core_radius && x.z() >= bottom && x.z() <= top_on_axis - tan_theta * rho;
  };
  const Vec3 low(m.axis_x_m - core_radius, m.axis_y_m - core_radius, bottom);
  const Vec3 high(m.axis_x_m + core_radius, m.axis_y_m + core_radius, std::max(bottom, top_on_axis));
  return solid_fraction(p, low, high, 0.5 * r_min, inside);
}

}  // namespace tidepile::granular
