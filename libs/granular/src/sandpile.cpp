#include "tidepile/granular/sandpile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "tidepile/core/error.hpp"
#include "tidepile/dem/force_terms.hpp"

namespace tidepile::granular {

namespace {

constexpr int kFloorWallIndex = 0;  // the plane is the first wall (walls are indexed planes first)

/// Radius of the funnel's inner surface at height z (cone below the top, cylinder above).
double funnel_radius_at(const Funnel& f, double z_m) {
  const double h = (z_m - f.outlet_height_m) / f.cone_height_m;
  return h >= 1.0 ? f.top_radius_m : f.outlet_radius_m + (f.top_radius_m - f.outlet_radius_m) * std::max(h, 0.0);
}

std::unique_ptr<dem::Simulation> make_simulation(const dem::Particles& particles, const SandpileConfig& c,
                                                 bool with_funnel) {
  dem::SimulationConfig sim;
  sim.dt_s = c.dt_s;
  sim.skin_m = c.skin_m;
  sim.overlap_limit_fraction = c.overlap_limit_fraction;
  sim.critical_speed_m_s = c.critical_speed_m_s;
  auto s = std::make_unique<dem::Simulation>(particles, std::vector<dem::Material>{c.material, c.ground_material}, sim);
  s->add_wall(dem::PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 1});
  if (with_funnel) {
    const Funnel& f = c.funnel;
    s->add_wall(dem::ConeWall{Vec3(0, 0, f.outlet_height_m), Vec3::UnitZ(), f.outlet_radius_m, f.top_radius_m,
                              f.cone_height_m, 0});
    s->add_wall(dem::CylinderWall{Vec3(0, 0, f.outlet_height_m + f.cone_height_m), Vec3::UnitZ(), f.top_radius_m,
                                  f.hopper_height_m, 0});
  }
  s->add_force_term(std::make_unique<dem::UniformGravity>(Vec3(0, 0, -c.gravity_m_s2)));
  return s;
}

/// Translational only: with mu_t = 0 (all SPEC materials) a grain's spin about a contact normal is
/// undamped, so the rotational part need not vanish for a pile whose grains are all at rest.
double kinetic_per_grain(const dem::Simulation& s, std::size_t free_grains) {
  return s.energies().kinetic_translational_J / static_cast<double>(free_grains);
}

/// Free grains not yet wholly below the outlet plane (still in the funnel).
std::size_t grains_in_funnel(const dem::Particles& p, std::size_t free_grains, double outlet_height_m) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < free_grains; ++i)
    if (p.position_m[i].z() + p.radius_m[i] > outlet_height_m) ++count;
  return count;
}

/// The funnel's walls cannot be removed from a Simulation: the state moves to a new one that has only
/// the floor, keeping the particles, the pair histories and the floor-contact histories exactly.
std::unique_ptr<dem::Simulation> without_funnel(const dem::Simulation& poured, const SandpileConfig& c) {
  dem::RestartState state = poured.export_state();
  std::vector<std::int64_t> wall_index, wall_particle;
  std::vector<Eigen::Index> kept_rows;
  for (std::size_t k = 0; k < state.wall_index.size(); ++k)
    if (state.wall_index[k] == kFloorWallIndex) {
      wall_index.push_back(kFloorWallIndex);
      wall_particle.push_back(state.wall_particle_id[k]);
      kept_rows.push_back(static_cast<Eigen::Index>(k));
    }
  MatN3 springs(static_cast<Eigen::Index>(kept_rows.size()), 3);
  for (std::size_t k = 0; k < kept_rows.size(); ++k)
    springs.row(static_cast<Eigen::Index>(k)) = state.wall_tangential_spring_m.row(kept_rows[k]);
  state.wall_index = std::move(wall_index);
  state.wall_particle_id = std::move(wall_particle);
  state.wall_tangential_spring_m = springs;
  auto settled = make_simulation(poured.particles(), c, false);
  settled->import_state(state);
  return settled;
}

}  // namespace

GrainDraw draw_grains(const SandpileConfig& config) {
  Rng rng(config.seed);
  GrainDraw draw;
  draw.free_radii_m = sample_radii(config.radii, config.free_grains, rng);
  draw.floor = build_rough_floor(config.floor_radius_m, config.radii.min_m, config.radii.max_m,
                                 [&] { return config.radii.quantile(rng.uniform01()); });
  return draw;
}

std::vector<Vec3> fill_funnel(Funnel& funnel, const std::vector<double>& radii, double radius_max_m, double gap,
                              Rng& rng) {
  const double spacing = 2.0 * radius_max_m * (1.0 + gap);
  const double clearance = radius_max_m * (1.0 + gap);
  // Distance to the cone along its normal is (R(z) - rho) cos(alpha), alpha the half-angle.
  const double cos_alpha = std::cos(std::atan2(funnel.top_radius_m - funnel.outlet_radius_m, funnel.cone_height_m));
  const int half_width = static_cast<int>(std::ceil(funnel.top_radius_m / spacing)) + 1;
  std::vector<Vec3> sites;
  for (int layer = 0; sites.size() < radii.size(); ++layer) {
    const double z = funnel.outlet_height_m + clearance + layer * spacing;
    const double shift = (layer % 2) * 0.5 * spacing;
    const bool in_cone = z < funnel.outlet_height_m + funnel.cone_height_m;
    for (int j = -half_width; j <= half_width && sites.size() < radii.size(); ++j)
      for (int i = -half_width; i <= half_width && sites.size() < radii.size(); ++i) {
        const double x = i * spacing + shift, y = j * spacing + shift;
        const double room = funnel_radius_at(funnel, z) - std::hypot(x, y);
        if ((in_cone ? room * cos_alpha : room) < clearance) continue;
        // Jitter within the gap breaks the lattice's symmetry without creating overlaps.
        const double jitter = 0.5 * gap * radius_max_m;
        sites.emplace_back(x + rng.uniform(-jitter, jitter), y + rng.uniform(-jitter, jitter), z);
      }
    if (layer > 100000) throw InputError("funnel: no lattice site fits; widen outlet_radius/top_radius");
  }
  const double top = sites.back().z() + clearance;
  funnel.hopper_height_m = std::max(spacing, top - funnel.outlet_height_m - funnel.cone_height_m);
  return sites;
}

namespace {
/// The jitter of the initial lattice has its own stream so the radii do not depend on the funnel.
Rng lattice_rng(const SandpileConfig& c) { return Rng(c.seed ^ 0x5a17d0c0ffeeULL); }
}  // namespace

Funnel filled_funnel(const SandpileConfig& config) {
  Funnel funnel = config.funnel;
  Rng rng = lattice_rng(config);
  Rng radii_rng(config.seed);
  fill_funnel(funnel, sample_radii(config.radii, config.free_grains, radii_rng), config.radii.max_m, config.lattice_gap,
              rng);
  return funnel;
}

Sandpile build_sandpile(const SandpileConfig& config, const BuildProgress& progress) {
  SandpileConfig c = config;
  GrainDraw draw = draw_grains(c);
  Rng jitter = lattice_rng(c);
  const std::vector<Vec3> start = fill_funnel(c.funnel, draw.free_radii_m, c.radii.max_m, c.lattice_gap, jitter);

  dem::Particles particles;
  const std::size_t n = c.free_grains;
  for (std::size_t i = 0; i < n; ++i)
    particles.add_with_density(static_cast<std::int64_t>(i), start[i], draw.free_radii_m[i], c.density_kg_m3, 0, false);
  for (std::size_t k = 0; k < draw.floor.centre_m.size(); ++k)
    particles.add_with_density(static_cast<std::int64_t>(n + k), draw.floor.centre_m[k], draw.floor.radius_m[k],
                               c.density_kg_m3, 0, true);

  Sandpile pile;
  const auto check_steps = std::max<std::int64_t>(1, std::llround(c.settle.check_interval_s / c.dt_s));
  auto sim = make_simulation(particles, c, true);
  const auto record = [&](int phase) {
    const dem::Energies e = sim->energies();
    pile.history.push_back({sim->time_s(), e.kinetic(), e.kinetic_translational_J, phase});
    if (progress) progress(sim->time_s(), phase == 0 ? "pour" : "settle", kinetic_per_grain(*sim, n));
  };

  record(0);
  pile.pour_end = "max_pour_time reached";
  std::size_t in_funnel = n;
  double last_outflow_s = -1;  // the stall clock starts with the first grain out
  // The pour counts against max_time too: a pile must be settled by then, pour included.
  while (sim->time_s() < std::min(c.max_pour_time_s, c.settle.max_time_s)) {
    sim->step(check_steps);
    record(0);
    const std::size_t now_in_funnel = grains_in_funnel(sim->particles(), n, c.funnel.outlet_height_m);
    if (now_in_funnel == 0) {
      pile.pour_end = "all grains below the outlet";
      break;
    }
    if (now_in_funnel != in_funnel) last_outflow_s = sim->time_s();
    in_funnel = now_in_funnel;
    // The pile has grown up to the outlet or an arch blocks it: lift the funnel now.
    if (last_outflow_s >= 0 && sim->time_s() - last_outflow_s >= c.pour_stall_time_s) {
      pile.pour_end = fmt::format("flow stalled with {} grains in the funnel", in_funnel);
      break;
    }
  }
  pile.pour_end_time_s = sim->time_s();
  const dem::Energies before = sim->energies();
  sim = without_funnel(*sim, c);
  const dem::Energies after = sim->energies();
  pile.funnel_removal_energy_J = before.balance() - after.balance();

  double below_since = -1;
  for (;;) {
    sim->step(check_steps);
    record(1);
    const double per_grain = kinetic_per_grain(*sim, n);
    if (per_grain >= c.settle.kinetic_energy_per_grain_J) {
      below_since = -1;
    } else if (below_since < 0) {
      below_since = sim->time_s();
    }
    if (below_since >= 0 && sim->time_s() - below_since >= c.settle.hold_time_s) break;
    if (sim->time_s() >= c.settle.max_time_s)
      throw NumericalError(fmt::format(
          "sandpile did not settle within max_time = {} s: kinetic energy per grain {:.3e} J at t = {:.1f} s, "
          "threshold {:.3e} J held for {} s; raise max_time, or check the material (a frictionless pile on a "
          "too small floor keeps spreading)",
          c.settle.max_time_s, per_grain, sim->time_s(), c.settle.kinetic_energy_per_grain_J, c.settle.hold_time_s));
  }
  pile.settled_time_s = sim->time_s();
  pile.steps = sim->step_count();
  pile.final_kinetic_per_grain_J = kinetic_per_grain(*sim, n);
  const dem::Energies end = sim->energies();
  // The ledger starts at zero (grains at rest, no contacts): what remains is integration error.
  pile.energy_balance_error_J = std::abs(before.balance()) + std::abs(end.balance() - after.balance());
  pile.energy_turnover_J = end.kinetic() + end.dissipated_J + std::abs(end.external_work_J);
  pile.particles = sim->particles();
  pile.floor = std::move(draw.floor);
  pile.funnel = c.funnel;
  return pile;
}

}  // namespace tidepile::granular
