// Free spins (issue 31): the spins no contact acts on or feels. Which part of a spin is free follows
// from the contact model (a frictionless contact reads no spin; a frictional one without twisting
// friction reads only the spin across its normal); the engine, stepped exactly, must then keep that
// part constant while the rest changes, and a nap that keeps it must close the energy ledger.
#include <gtest/gtest.h>

#include "dem_scenes.hpp"
#include "tidepile/dem/grain_sleep.hpp"

using namespace tidepile;
using namespace tidepile::dem;
using namespace tidepile::dem::test;

namespace {

constexpr double g_m_s2 = 1e-3;
constexpr double dt_s = 1e-4;
const Vec3 spin_rad_s(0.3, -0.2, 5.0);

Material frictional(double mu_t = 0) { return custom_material(0.6, 0.1, mu_t, 0.5, 0.5, 1e3, 2.86e2); }
Material frictionless() { return custom_material(0, 0, 0, 0.5, 0.5, 1e3, 0); }

/// Spheres of radius_m in a row along x, touching (overlap 1 % of the radius), all of material 0,
/// one of material 1 where `other` says, over the plane z = 0 of material `plane` when `on_plane`.
std::unique_ptr<Simulation> row_of(int n, const std::vector<Material>& materials, int plane, bool on_plane,
                                   int other = -1) {
  Particles p;
  const double z = on_plane ? 0.99 * radius_m : 10 * radius_m;
  for (int k = 0; k < n; ++k) {
    const std::size_t i =
        p.add(k, Vec3(1.98 * radius_m * k, 0, z), radius_m, sphere_mass_kg(), k == other ? 1 : 0, false);
    p.spin_rad_s[i] = spin_rad_s;
  }
  auto sim = std::make_unique<Simulation>(std::move(p), materials, open_config(dt_s));
  sim->add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), plane});
  return sim;
}

void expect_vec_eq(const Vec3& a, const Vec3& b, const char* what) {
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(a(c), b(c)) << what << ", component " << c;
}

}  // namespace

TEST(FreeSpin, ContactsLeaveAllOfASpinItsPartAlongTheOneFrictionalNormalOrNone) {
  const Vec3 along_z(0, 0, spin_rad_s.z());
  {  // no contact at all: the whole spin
    const auto sim = row_of(1, {frictional()}, 0, false);
    expect_vec_eq(free_spins(*sim)[0], spin_rad_s, "a sphere alone");
  }
  {  // two frictionless spheres touching, in the air: each its whole spin
    const auto sim = row_of(2, {frictionless()}, 0, false);
    for (const Vec3& s : free_spins(*sim)) expect_vec_eq(s, spin_rad_s, "frictionless neighbours");
  }
  {  // on a frictional plane: the spin about its normal
    const auto sim = row_of(1, {frictional()}, 0, true);
    expect_vec_eq(free_spins(*sim)[0], along_z, "on a frictional plane");
  }
  {  // frictionless spheres, touching each other, on a frictional plane (the smooth pile on its floor)
    const auto sim = row_of(2, {frictionless(), frictional()}, 1, true);
    for (const Vec3& s : free_spins(*sim)) expect_vec_eq(s, along_z, "frictionless neighbours on a frictional plane");
  }
  {  // frictional spheres touching each other on the plane: two frictional normals, nothing free
    const auto sim = row_of(2, {frictional()}, 0, true);
    for (const Vec3& s : free_spins(*sim)) expect_vec_eq(s, Vec3::Zero(), "two frictional contacts");
  }
  {  // twisting friction on the plane reads the spin along its normal too
    const auto sim = row_of(1, {frictional(0.1)}, 0, true);
    expect_vec_eq(free_spins(*sim)[0], Vec3::Zero(), "twisting friction");
  }
  {  // a fixed sphere is no grain: nothing of it counts as free
    auto sim = row_of(1, {frictional()}, 0, false);
    Particles p = sim->particles();
    p.fixed[0] = 1;
    p.inv_mass_1_kg[0] = p.inv_inertia_1_kg_m2[0] = 0;
    const Simulation fixed(std::move(p), {frictional()}, open_config(dt_s));
    expect_vec_eq(free_spins(fixed)[0], Vec3::Zero(), "a fixed sphere");
  }
}

// The engine, stepped exactly, agrees: a sphere resting on a frictional plane under gravity keeps its
// spin about the normal to the bit, while the rest of its spin, which the plane's sliding and
// rolling friction act on, is brought down.
TEST(FreeSpin, TheEngineKeepsTheFreePartConstantAndChangesTheRest) {
  auto sim = sphere_on_plane(frictional(), g_m_s2, dt_s);
  sim->particles_mut().spin_rad_s[0] = spin_rad_s;
  const Vec3 free = free_spins(*sim)[0];
  ASSERT_EQ(free, Vec3(0, 0, spin_rad_s.z()));
  sim->step(20000);  // 2 s
  const Vec3& spin = sim->particles().spin_rad_s[0];
  EXPECT_EQ(spin.z(), free.z()) << "no torque about the normal";
  EXPECT_LT(spin.head<2>().norm(), 0.5 * spin_rad_s.head<2>().norm()) << "friction acts across the normal: " << spin;
}

// A nap that keeps the free spins leaves them as they were, zeroes the rest of the motion and books it
// as dissipated: the energy ledger (Energies::balance) is unchanged by it, as by a nap that zeroes all.
TEST(FreeSpin, ANapKeepsTheFreeSpinsAndTheLedgerCloses) {
  for (const bool keep : {true, false}) {
    auto sim = row_of(2, {frictionless(), frictional()}, 1, true);
    sim->add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -g_m_s2)));
    sim->particles_mut().velocity_m_s[0] = Vec3(1e-4, 0, 0);
    sim->step(10);
    const std::vector<Vec3> free = free_spins(*sim);
    const double before = sim->energies().balance();
    sim->sleep_steps(100, keep ? free : std::vector<Vec3>{});
    for (std::size_t i = 0; i < free.size(); ++i) {
      expect_vec_eq(sim->particles().spin_rad_s[i], keep ? free[i] : Vec3::Zero(), keep ? "kept" : "zeroed");
      expect_vec_eq(sim->particles().velocity_m_s[i], Vec3::Zero(), "at rest");
    }
    EXPECT_NEAR(sim->energies().balance(), before, 1e-12 * std::abs(before)) << (keep ? "kept" : "zeroed");
  }
}
