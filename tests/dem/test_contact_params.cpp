#include <gtest/gtest.h>

#include <cmath>

#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/dem/contact_params.hpp"
#include "tidepile/dem/material.hpp"

using namespace tidepile;
using namespace tidepile::dem;

// A linear spring–dashpot has the closed-form restitution ε = exp(−ξπ/√(1−ξ²)):
// the damping from eq. 15 must reproduce the ε it was built from.
TEST(ContactParams, DampingRatioInvertsToRestitution) {
  for (double eps : {0.1, 0.55, 0.95}) {
    const double xi = damping_ratio(83.3, 0.01, eps);
    EXPECT_NEAR(std::exp(-xi * pi / std::sqrt(1 - xi * xi)), eps, 1e-12);
  }
  EXPECT_EQ(damping_coefficient_kg_s(83.3, 0.01, 1.0), 0.0);
}

TEST(ContactParams, UndampedDurationIsHalfPeriod) {
  const double k = 83.3, mu = 0.02;
  EXPECT_NEAR(contact_duration_s(k, mu, 1.0), pi * std::sqrt(mu / k), 1e-15);
}

TEST(Materials, NamedTableAndUnknownName) {
  EXPECT_DOUBLE_EQ(material_by_name("gravel").mu_r, 3.0);
  EXPECT_DOUBLE_EQ(material_by_name("glass_beads").mu_s, 0.43);
  EXPECT_THROW(material_by_name("sand"), InputError);
}
