#include "tidepile/avalanche/shape.hpp"

#include <algorithm>
#include <cmath>

#include "tidepile/dem/particles.hpp"

namespace tidepile::avalanche {

namespace {

dem::Particles particles_of(const MatN3& x, const Grains& g) {
  dem::Particles p;
  for (Eigen::Index i = 0; i < g.size(); ++i)
    p.add(g.id(i), x.row(i).transpose(), g.radius_m(i), g.mass_kg(i), 0, g.fixed(i) != 0);
  return p;
}

double horizontal_distance_m(const MatN3& x, Eigen::Index i, double axis_x_m, double axis_y_m) {
  return std::hypot(x(i, 0) - axis_x_m, x(i, 1) - axis_y_m);
}

}  // namespace

double floor_top_m(const MatN3& x, const Grains& g) {
  double sum = 0;
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < g.size(); ++i)
    if (g.fixed(i)) sum += x(i, 2) + g.radius_m(i), ++n;
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

PileShape pile_shape(const MatN3& x, const Grains& g, granular::ConeFitBand band) {
  // θ_S, height and outline by the sandpile stage's own measure (docs/sandpile.md).
  const granular::PileMetrics m = granular::measure_pile(particles_of(x, g), floor_top_m(x, g), band);
  return {m.axis_x_m, m.axis_y_m, m.height_m, m.base_radius_m, m.slope_angle_rad};
}

VecX RadialBins::centres_m() const {
  return (VecX::LinSpaced(count, 0.0, static_cast<double>(count - 1)).array() + 0.5).matrix() * width_m;
}

RadialBins radial_bins(const MatN3& before, const MatN3& after, const Grains& g, double axis_x_m, double axis_y_m,
                       double width_m) {
  double outer_m = 0;
  for (Eigen::Index i = 0; i < g.size(); ++i)
    if (!g.fixed(i))
      outer_m = std::max({outer_m, horizontal_distance_m(before, i, axis_x_m, axis_y_m),
                          horizontal_distance_m(after, i, axis_x_m, axis_y_m)});
  const auto count = static_cast<Eigen::Index>(std::floor(outer_m / width_m)) + 1;
  return {axis_x_m, axis_y_m, width_m, count};
}

VecX height_profile_m(const MatN3& x, const Grains& g, const RadialBins& bins, double floor_top) {
  VecX h = VecX::Zero(bins.count);
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    if (g.fixed(i)) continue;
    const auto bin =
        static_cast<Eigen::Index>(horizontal_distance_m(x, i, bins.axis_x_m, bins.axis_y_m) / bins.width_m);
    if (bin < bins.count) h(bin) = std::max(h(bin), x(i, 2) + g.radius_m(i) - floor_top);
  }
  return h;
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::none:
      return "none";
    case Outcome::local_slides:
      return "local_slides";
    case Outcome::avalanche:
      return "avalanche";
  }
  return "?";
}

Outcome classify(std::int64_t displaced, std::int64_t free_grains, double slope_change_rad,
                 const ClassificationRule& rule) {
  // Thresholds are parameters; the rule is documented in docs/avalanche.md.
  const double fraction = free_grains > 0 ? static_cast<double>(displaced) / static_cast<double>(free_grains) : 0.0;
  const bool slope =
      rule.avalanche_slope_change_rad > 0 && std::abs(slope_change_rad) >= rule.avalanche_slope_change_rad;
  if (displaced > 0 && (fraction >= rule.avalanche_fraction || slope)) return Outcome::avalanche;
  if (displaced >= rule.slide_min_grains) return Outcome::local_slides;
  return Outcome::none;
}

}  // namespace tidepile::avalanche
