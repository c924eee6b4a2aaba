// The pile's solid fraction against the packing fractions of regular lattices of equal spheres
// (simple cubic π/6, face-centred cubic π/(3√2)), in a box and in the core of a cone of them.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tidepile/granular/pile_metrics.hpp"

namespace {
using namespace tidepile;

constexpr double kRadiusM = 0.01;

/// Free spheres of radius kRadiusM at the points of a lattice (cube side a, the given basis) that
/// `keep` accepts, over n cells a side from the origin.
dem::Particles lattice(int n, double a, const std::vector<Vec3>& basis, const std::function<bool(const Vec3&)>& keep) {
  dem::Particles p;
  std::int64_t id = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const Vec3& b : basis) {
          const Vec3 x = a * (Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)) + b);
          if (keep(x)) p.add_with_density(id++, x, kRadiusM, 2500.0, 0, false);
        }
  return p;
}

const std::vector<Vec3> kSimpleCubic{Vec3::Zero()};
const std::vector<Vec3> kFaceCentred{Vec3::Zero(), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
const double kSimpleCubicFraction = std::numbers::pi / 6.0;                          // 0.5236
const double kFaceCentredFraction = std::numbers::pi / (3.0 * std::numbers::sqrt2);  // 0.7405

/// The fraction in a box well inside the lattice, on a grid not commensurate with it.
double inner_box_fraction(const dem::Particles& p, double side_m) {
  const Vec3 low = Vec3::Constant(0.25 * side_m), high = Vec3::Constant(0.75 * side_m);
  return granular::solid_fraction(p, low, high, 0.37 * kRadiusM, [](const Vec3&) { return true; });
}

TEST(PileMetrics, SolidFractionOfRegularLatticesIsTheirPackingFraction) {
  const auto all = [](const Vec3&) { return true; };
  const double cubic = inner_box_fraction(lattice(12, 2 * kRadiusM, kSimpleCubic, all), 12 * 2 * kRadiusM);
  EXPECT_NEAR(cubic, kSimpleCubicFraction, 0.005);
  const double fcc_side = 2 * std::numbers::sqrt2 * kRadiusM;  // touching along the face diagonals
  const double fcc = inner_box_fraction(lattice(10, fcc_side, kFaceCentred, all), 10 * fcc_side);
  EXPECT_NEAR(fcc, kFaceCentredFraction, 0.005);
}

TEST(PileMetrics, SolidFractionOfAnEmptyRegionIsUnknown) {
  const auto p = lattice(4, 2 * kRadiusM, kSimpleCubic, [](const Vec3&) { return true; });
  EXPECT_TRUE(std::isnan(
      granular::solid_fraction(p, Vec3::Zero(), Vec3::Constant(0.05), 0.004, [](const Vec3&) { return false; })));
}

// A cone of simple-cubic spheres on the plane: the core stays inside it (its fraction is the
// lattice's, not diluted by the air above the surface or the gaps at the plane), and a pile too low
// for a core gives NaN.
TEST(PileMetrics, CoreSolidFractionOfALatticeConeIsTheLatticesFraction) {
  const double a = 2 * kRadiusM, centre = 20 * a, height = 14 * a;
  const auto in_cone = [&](const Vec3& x) {
    return x.z() + kRadiusM <= height - std::hypot(x.x() - centre, x.y() - centre) * std::tan(0.6);
  };
  dem::Particles cone = lattice(41, a, kSimpleCubic, in_cone);
  for (Vec3& x : cone.position_m) x.z() += kRadiusM;  // resting on the plane z = 0
  const granular::PileMetrics m = granular::measure_pile(cone, 0.0);
  ASSERT_GT(m.slope_angle_rad, 0.3);
  EXPECT_NEAR(granular::core_solid_fraction(cone, m, 0.0), kSimpleCubicFraction, 0.01);

  dem::Particles layer = lattice(20, a, kSimpleCubic, [&](const Vec3& x) { return x.z() < a; });
  for (Vec3& x : layer.position_m) x.z() += kRadiusM;
  EXPECT_TRUE(std::isnan(granular::core_solid_fraction(layer, granular::measure_pile(layer, 0.0), 0.0)));
}

}  // namespace
