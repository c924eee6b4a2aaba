// Time-step study of the DEM integrator (issue 11): error against dt and against run time on the
// binary collisions with closed forms (dem/analytic_cases.hpp), with the observed orders.
//   build/bin/tidepile-study-dem-dt            (prints the Markdown table of docs/numerics.md)
#include <chrono>
#include <cmath>
#include <cstdio>

#include "tidepile/dem/analytic_cases.hpp"
#include "tidepile/dem/contact_params.hpp"
#include "tidepile/dem/material.hpp"

using namespace tidepile;
using namespace tidepile::dem;

namespace {
constexpr double radius_m = 0.0146, density_kg_m3 = 2500, approach_m_s = 0.05;  // the default grain

double seconds_of(const std::function<void()>& work) {
  const auto t0 = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main() {
  const Material gravel = material_by_name("gravel");
  const double mass = density_kg_m3 * 4.0 / 3.0 * 3.14159265358979323846 * std::pow(radius_m, 3);
  const double t_c = contact_duration_s(gravel.k_n_kg_s2, mass / 2, gravel.eps_n);
  const double t_c_elastic = contact_duration_s(gravel.k_n_kg_s2, mass / 2, 1.0);
  std::printf(
      "| t_c/dt | restitution error | order | contact-time error | order | elastic energy error | order "
      "| wall time [ms] |\n|---|---|---|---|---|---|---|---|\n");
  double previous[3] = {0, 0, 0};
  for (double per_contact : {10.0, 20.0, 40.0, 80.0, 160.0, 320.0}) {
    CollisionMeasure c;
    double energy = 0;
    const double wall = seconds_of([&] {
      c = head_on_collision(gravel, radius_m, density_kg_m3, approach_m_s, t_c / per_contact);
      energy =
          oblique_elastic_energy_error(gravel, radius_m, density_kg_m3, t_c_elastic / per_contact, 6 * t_c_elastic);
    });
    const double errors[3] = {std::abs(c.restitution / gravel.eps_n - 1), std::abs(c.duration_s / t_c - 1), energy};
    std::printf("| %.0f |", per_contact);
    for (int k = 0; k < 3; ++k) {
      if (previous[k] > 0)
        std::printf(" %.2e | %.2f |", errors[k], std::log2(previous[k] / errors[k]));
      else
        std::printf(" %.2e | — |", errors[k]);
      previous[k] = errors[k];
    }
    std::printf(" %.1f |\n", 1e3 * wall);
  }
  return 0;
}
