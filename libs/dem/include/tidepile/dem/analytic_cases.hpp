#pragma once
// Binary collisions with closed forms (SRM12 eq. 15, 36–38): the engine's tests and the
// time-step study (bench/dem_dt_study.cpp) measure the integrator on the same cases.
#include <functional>

#include "tidepile/dem/simulation.hpp"

namespace tidepile::dem {

struct CollisionMeasure {
  double restitution = 0;  ///< separation speed / approach speed along the normal
  double duration_s = 0;   ///< contact time, its start and end interpolated between steps
  bool completed = false;
};

/// Steps `sim` until the gap (`gap_of`, m) has closed and reopened; `separation_speed_of` gives
/// the normal speed after, `approach_m_s` the one before.
CollisionMeasure measure_collision(Simulation& sim, const std::function<double(const Particles&)>& gap_of,
                                   const std::function<double(const Particles&)>& separation_speed_of,
                                   double approach_m_s);

/// Two equal spheres (radius, density) meeting head-on at `approach_m_s` from a gap of 1e-4 m,
/// material m (its μ's are irrelevant head-on), step dt_s.
CollisionMeasure head_on_collision(const Material& m, double radius_m, double density_kg_m3, double approach_m_s,
                                   double dt_s);

/// Largest relative energy-balance error over an oblique elastic collision of two unequal spinning
/// spheres (radius 1 and 1.2 r, density, k_n of m, frictionless), averaged over 8 start phases
/// of the contact within a step, over `duration_s`.
double oblique_elastic_energy_error(const Material& m, double radius_m, double density_kg_m3, double dt_s,
                                    double duration_s);

}  // namespace tidepile::dem
