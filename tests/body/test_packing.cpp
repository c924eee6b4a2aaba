// Sphere models: the close-packed count, mass properties against the homogeneous ellipsoid,
// and the random bimodal packing.
#include <gtest/gtest.h>

#include <array>
#include <set>

#include "body_fixtures.hpp"
#include "tidepile/core/error.hpp"

namespace {
using namespace tidepile;
using namespace tidepile::body;
using namespace tidepile::body::testing;

TEST(Packing, ClosePackedLatticeReachesTheCountAndTheEllipsoidsMassProperties) {
  const Ellipsoid shape = default_ellipsoid();
  const double volume = 4.0 / 3.0 * M_PI * std::pow(scene::equivalent_radius_m, 3);
  ASSERT_NEAR(shape.volume_m3() / volume, 1.0, 1e-14);
  EXPECT_NEAR(shape.semi_axes_m.x(), 219.1, 0.05);  // SPEC §3: 219.1, 156.5, 125.2 m
  EXPECT_NEAR(shape.semi_axes_m.y(), 156.5, 0.05);
  EXPECT_NEAR(shape.semi_axes_m.z(), 125.2, 0.05);
  for (const Lattice lattice : {Lattice::hcp, Lattice::fcc}) {
    const LatticeFill fill = lattice_fill_to_count(shape, lattice, scene::lattice_sphere_count);
    EXPECT_EQ(fill.spheres.size(), scene::lattice_sphere_count) << to_string(lattice);
    for (Eigen::Index i = 0; i < fill.spheres.size(); ++i)
      ASSERT_TRUE(shape.contains(fill.spheres.centre_m.row(i).transpose()));
    EXPECT_NEAR(smallest_gap_m(fill.spheres), 0.0, 1e-9 * fill.radius_m);  // touching, never overlapping
    const Model m = to_model(fill.spheres);
    const Vec3 homogeneous = homogeneous_principal_moments(shape, scene::body_mass_kg);
    // Measured: the lattice's moments are within 0.4–1.0% of the homogeneous ellipsoid's and σ
    // within 0.005 of its 0.7273 (hcp 0.7316, fcc 0.7232); the paper's pile had σ ≈ 0.73.
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(m.properties.principal_moments_kg_m2(k) / homogeneous(k), 1.0, 0.015) << to_string(lattice);
    EXPECT_NEAR(shape_factor(m.properties.principal_moments_kg_m2), shape_factor(homogeneous), 0.006);
    EXPECT_NEAR(shape_factor(homogeneous), 0.7273, 5e-5);  // (2.6 − 1.64)/(2.96 − 1.64)
    // Body frame: centred, principal, right-handed, x the smallest moment.
    EXPECT_LT(m.properties.centre_of_mass_m.norm(), 1e-9);
    const Mat3& I = m.properties.inertia_kg_m2;
    EXPECT_LT((I - Mat3(I.diagonal().asDiagonal())).norm() / I.norm(), 1e-12);
    EXPECT_LT(I(0, 0), I(1, 1));
    EXPECT_LT(I(1, 1), I(2, 2));
    const auto markers = choose_markers(m.spheres);
    Mat3 triad;
    for (int k = 0; k < 3; ++k) triad.col(k) = m.spheres.centre_m.row(markers[static_cast<std::size_t>(k)]).transpose();
    EXPECT_GT(triad.determinant(), 0.5 * triad.col(0).norm() * triad.col(1).norm() * triad.col(2).norm());
  }
}

// The symmetric fcc placement: every sphere's mirror images in the three principal planes are
// spheres of the model (bit for bit), so its centre of mass is at the origin by symmetry (no shift),
// its inertia tensor diagonal, and a sphere centre lies on each axis under each pole.
TEST(Packing, SymmetricFccIsMirrorSymmetricWithItsCentreOfMassAtTheOrigin) {
  const Ellipsoid shape = default_ellipsoid();
  const LatticeFill fill =
      lattice_fill_to_count(shape, Lattice::fcc, scene::lattice_sphere_count, Placement::symmetric);
  const SphereSet& s = fill.spheres;
  EXPECT_NEAR(static_cast<double>(s.size()), scene::lattice_sphere_count, 0.001 * scene::lattice_sphere_count);
  EXPECT_NEAR(smallest_gap_m(s), 0.0, 1e-9 * fill.radius_m);  // close packed: touching, never overlapping
  std::set<std::array<double, 3>> centres;
  for (Eigen::Index i = 0; i < s.size(); ++i) centres.insert({s.centre_m(i, 0), s.centre_m(i, 1), s.centre_m(i, 2)});
  for (const auto& c : centres)
    for (int axis = 0; axis < 3; ++axis) {
      auto mirror = c;
      mirror[static_cast<std::size_t>(axis)] = -mirror[static_cast<std::size_t>(axis)];
      ASSERT_TRUE(centres.count(mirror)) << c[0] << " " << c[1] << " " << c[2] << " axis " << axis;
    }
  for (int axis = 0; axis < 3; ++axis) {
    int on_axis = 0;
    for (const auto& c : centres) on_axis += c[(axis + 1) % 3] == 0.0 && c[(axis + 2) % 3] == 0.0 && c[axis] > 0;
    EXPECT_GT(on_axis, 0) << "no sphere under the pole of axis " << axis;
  }
  const VecX masses = sphere_masses(s, scene::body_mass_kg);
  const MassProperties raw = mass_properties(s, masses);
  EXPECT_LT(raw.centre_of_mass_m.norm(), 1e-12 * shape.semi_axes_m.x());
  EXPECT_LT((raw.principal_axes - Mat3::Identity()).norm(), 1e-12);
  EXPECT_THROW(lattice_fill_to_count(shape, Lattice::hcp, 100, Placement::symmetric), InputError);
}

// The ellipsoid body model: the homogeneous ellipsoid's exact moments and markers on its axes.
TEST(Packing, EllipsoidModelHasTheHomogeneousMomentsAndSurfaceMarkers) {
  const Ellipsoid shape = default_ellipsoid();
  const RigidModel m = rigid_model(SphereSet{MatN3(0, 3), VecX(0)}, shape, scene::body_mass_kg);
  const Vec3 h = homogeneous_principal_moments(shape, scene::body_mass_kg);
  EXPECT_EQ(m.inertial.principal_moments_kg_m2, h);
  EXPECT_EQ(Mat3(m.inertial.inertia_kg_m2), Mat3(h.asDiagonal()));
  EXPECT_EQ(m.inertial.mass_kg, scene::body_mass_kg);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(m.marker_index(k), -1);
    EXPECT_EQ(shape.level(m.marker_position_m.row(k).transpose()), 1.0);
  }
}

TEST(Packing, BimodalRandomPackingIsNonOverlappingAndSeeded) {
  const Ellipsoid shape = default_ellipsoid();
  const std::vector<SphereSpecies> species{{scene::bimodal_big_radius_m, scene::bimodal_big_count},
                                           {scene::bimodal_small_radius_m, scene::bimodal_small_count}};
  const SphereSet a = random_packing(shape, species, 3);
  EXPECT_EQ(a.size(), scene::bimodal_big_count + scene::bimodal_small_count);
  EXPECT_EQ((a.radius_m.array() == scene::bimodal_big_radius_m).count(), scene::bimodal_big_count);
  EXPECT_GE(smallest_gap_m(a), 0.0);
  for (Eigen::Index i = 0; i < a.size(); ++i) ASSERT_TRUE(shape.contains(a.centre_m.row(i).transpose()));
  const SphereSet again = random_packing(shape, species, 3);
  EXPECT_EQ(again.centre_m, a.centre_m);  // bit-identical for a seed
}

}  // namespace
