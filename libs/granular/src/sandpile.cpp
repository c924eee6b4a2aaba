#include "tidepile/granular/sandpile.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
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
  s->add_wall(dem::PlaneWall{Vec3::Zero(), Vec3::UnitZ(), ground_material_index});
  if (with_funnel) {
    const Funnel& f = c.funnel;
    s->add_wall(dem::ConeWall{Vec3(0, 0, f.outlet_height_m), Vec3::UnitZ(), f.outlet_radius_m, f.top_radius_m,
                              f.cone_height_m, pile_material_index});
    s->add_wall(dem::CylinderWall{Vec3(0, 0, f.outlet_height_m + f.cone_height_m), Vec3::UnitZ(), f.top_radius_m,
                                  f.hopper_height_m, pile_material_index});
  }
  s->add_force_term(std::make_unique<dem::UniformGravity>(Vec3(0, 0, -c.gravity_m_s2)));
  return s;
}

/// Translational only: with mu_t = 0 (all SPEC materials) a grain's spin about a contact normal is
/// undamped, so the rotational part need not vanish for a pile whose grains are all at rest.
double kinetic_per_grain(const dem::Simulation& s, std::size_t free_grains) {
  return s.energies().kinetic_translational_J / static_cast<double>(free_grains);
}

/// A grain is in the funnel when it reaches above the outlet plane within the funnel's radius (a grain
/// bouncing beside the outlet is not in it).
bool in_funnel(const dem::Particles& p, std::size_t i, const Funnel& f) {
  const Vec3& x = p.position_m[i];
  return x.z() + p.radius_m[i] > f.outlet_height_m && std::hypot(x.x(), x.y()) < funnel_radius_at(f, x.z());
}

/// Released grains in the funnel.
std::size_t grains_in_funnel(const dem::Particles& p, std::size_t free_grains, const Funnel& f) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < free_grains; ++i) count += !p.fixed[i] && in_funnel(p, i, f);
  return count;
}

/// Keeps the listed rows of a history matrix (a model without that history has 0 rows: kept as is).
MatN3 keep_rows(const MatN3& m, const std::vector<Eigen::Index>& rows, std::size_t all) {
  if (static_cast<std::size_t>(m.rows()) != all) return m;
  MatN3 out(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t k = 0; k < rows.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = m.row(rows[k]);
  return out;
}

/// A grain moved from its parking place to a release site, where it starts at rest.
struct Release {
  std::size_t index = 0;
  Vec3 site_m;
};

/// How a rebuild moves a grain: not at all, up with the lifted funnel (its contacts with the grains
/// and walls that rose with it keep their histories), or alone (released or parked higher: all dropped).
enum Move : std::uint8_t { kStays = 0, kRisesWithFunnel = 1, kMovedAlone = 2 };

/// What a scene rebuild changes besides the walls.
struct SceneEdit {
  std::vector<Release> releases;
  double parking_lift_m = 0;        ///< the parked grains move up by this
  double funnel_lift_m = 0;         ///< the funnel has moved up by this, and with it ...
  std::vector<std::uint8_t> rises;  ///< ... the grains flagged here (one flag per particle)
};

/// Keeps the contact histories of the pairs and wall contacts whose two sides moved together; the
/// funnel's walls rise with kRisesWithFunnel grains, the floor plane (wall index 0) stays.
void drop_histories(dem::RestartState& state, const std::vector<std::uint8_t>& move, bool with_funnel,
                    bool funnel_lifted) {
  std::vector<Eigen::Index> pair_rows, wall_rows;
  std::vector<std::int64_t> pair_p, pair_q, wall_index, wall_particle;
  const auto of = [&](std::int64_t id) { return move[static_cast<std::size_t>(id)]; };
  for (std::size_t k = 0; k < state.pair_id_p.size(); ++k) {
    if (of(state.pair_id_p[k]) != of(state.pair_id_q[k]) || of(state.pair_id_p[k]) == kMovedAlone) continue;
    pair_rows.push_back(static_cast<Eigen::Index>(k));
    pair_p.push_back(state.pair_id_p[k]);
    pair_q.push_back(state.pair_id_q[k]);
  }
  for (std::size_t k = 0; k < state.wall_index.size(); ++k) {
    const bool floor = state.wall_index[k] == kFloorWallIndex;
    const std::uint8_t wall_move = !floor && funnel_lifted ? kRisesWithFunnel : kStays;
    if (of(state.wall_particle_id[k]) != wall_move || !(with_funnel || floor)) continue;
    wall_rows.push_back(static_cast<Eigen::Index>(k));
    wall_index.push_back(state.wall_index[k]);
    wall_particle.push_back(state.wall_particle_id[k]);
  }
  state.pair_tangential_spring_m = keep_rows(state.pair_tangential_spring_m, pair_rows, state.pair_id_p.size());
  state.pair_rolling_spring_rad = keep_rows(state.pair_rolling_spring_rad, pair_rows, state.pair_id_p.size());
  state.wall_tangential_spring_m = keep_rows(state.wall_tangential_spring_m, wall_rows, state.wall_index.size());
  state.wall_rolling_spring_rad = keep_rows(state.wall_rolling_spring_rad, wall_rows, state.wall_index.size());
  state.pair_id_p = std::move(pair_p);
  state.pair_id_q = std::move(pair_q);
  state.wall_index = std::move(wall_index);
  state.wall_particle_id = std::move(wall_particle);
}

/// Moves grain i up by dz_m in both the particle set and the exported state.
void raise(dem::Particles& particles, dem::RestartState& state, std::size_t i, double dz_m) {
  particles.position_m[i].z() += dz_m;
  state.position_m(static_cast<Eigen::Index>(i), 2) += dz_m;
}

/// A parked (fixed) grain made free to move.
void unpark(dem::Particles& particles, std::size_t i) {
  particles.fixed[i] = 0;
  particles.inv_mass_1_kg[i] = 1.0 / particles.mass_kg[i];
  particles.inv_inertia_1_kg_m2[i] = 1.0 / particles.inertia_kg_m2[i];
}

/// A parked grain freed at its release site, at rest, with the force of the last evaluation set to its
/// weight (no contacts: its site is clear), so the first half-kick is exact.
void free_at_site(dem::Particles& particles, dem::RestartState& state, const Release& r, double gravity_m_s2) {
  const auto i = r.index;
  const auto row = static_cast<Eigen::Index>(i);
  unpark(particles, i);
  particles.position_m[i] = r.site_m;
  state.position_m.row(row) = r.site_m.transpose();
  state.velocity_m_s.row(row).setZero();
  state.spin_rad_s.row(row).setZero();
  state.contact_force_N.row(row).setZero();
  state.torque_Nm.row(row).setZero();
  if (state.friction_torque_Nm.rows() == state.torque_Nm.rows()) state.friction_torque_Nm.row(row).setZero();
  state.external_force_N.row(row) = Vec3(0, 0, -gravity_m_s2 * particles.mass_kg[i]).transpose();
}

/// Walls cannot be moved or removed in a Simulation nor particles unfixed: the state moves to a new
/// scene (with the funnel where c puts it, or without it) with the edit applied. Everything else (the
/// histories of the contacts whose sides moved together, velocities, ledgers) carries over.
std::unique_ptr<dem::Simulation> rebuilt(const dem::Simulation& s, const SandpileConfig& c, bool with_funnel,
                                         const SceneEdit& edit) {
  dem::RestartState state = s.export_state();
  dem::Particles particles = s.particles();
  std::vector<std::uint8_t> move(particles.size(), kStays);
  for (std::size_t i = 0; i < c.free_grains; ++i)
    if (edit.funnel_lift_m > 0 && edit.rises[i]) {
      move[i] = kRisesWithFunnel;
      raise(particles, state, i, edit.funnel_lift_m);
    } else if (edit.parking_lift_m > 0 && particles.fixed[i]) {
      move[i] = kMovedAlone;
      raise(particles, state, i, edit.parking_lift_m);
    }
  for (const Release& r : edit.releases) {
    move[r.index] = kMovedAlone;
    free_at_site(particles, state, r, c.gravity_m_s2);
  }
  drop_histories(state, move, with_funnel, edit.funnel_lift_m > 0);
  auto next = make_simulation(particles, c, with_funnel);
  next->import_state(state);
  return next;
}

/// The release sites of the funnel that no free grain is near, each given the next parked grain (in id
/// order) with a horizontal jitter within the lattice gap.
std::vector<Release> plan_releases(const dem::Particles& p, std::size_t free_grains, std::size_t& next_parked,
                                   const std::vector<Vec3>& sites, const SandpileConfig& c, Rng& jitter) {
  const double spacing = 2.0 * c.radii.max_m * (1.0 + c.lattice_gap);
  const double wobble = 0.5 * c.lattice_gap * c.radii.max_m;  // within the gap: no overlaps, no lattice symmetry
  std::vector<Release> out;
  for (const Vec3& site : sites) {
    if (next_parked == free_grains) break;
    bool clear = true;
    for (std::size_t i = 0; i < free_grains && clear; ++i)
      clear = p.fixed[i] || (p.position_m[i] - site).squaredNorm() >= spacing * spacing;
    if (!clear) continue;
    const double dx = jitter.uniform(-wobble, wobble), dy = jitter.uniform(-wobble, wobble);
    out.push_back({next_parked++, site + Vec3(dx, dy, 0)});
  }
  return out;
}

/// Top of the pile under the funnel: the highest top of a released grain not in the funnel and slower
/// than rest_speed (a grain falling out of the outlet is not the pile).
double pile_top_m(const dem::Particles& p, std::size_t free_grains, const Funnel& f, double rest_speed_m_s) {
  double top = 0;
  for (std::size_t i = 0; i < free_grains; ++i)
    if (!p.fixed[i] && !in_funnel(p, i, f) && p.velocity_m_s[i].squaredNorm() < rest_speed_m_s * rest_speed_m_s)
      top = std::max(top, p.position_m[i].z() + p.radius_m[i]);
  return top;
}

/// The grains that rise with the funnel by lift_m: those in it, and any released grain one of them
/// would otherwise be pushed into (a grain resting on the funnel's outside), until none is.
std::vector<std::uint8_t> rising_grains(const dem::Particles& p, std::size_t free_grains, const Funnel& f,
                                        double lift_m) {
  std::vector<std::uint8_t> rises(p.size(), 0);
  for (std::size_t i = 0; i < free_grains; ++i) rises[i] = !p.fixed[i] && in_funnel(p, i, f);
  for (bool grew = true; grew;) {
    grew = false;
    for (std::size_t j = 0; j < free_grains; ++j) {
      if (rises[j] || p.fixed[j]) continue;
      for (std::size_t i = 0; i < free_grains && !rises[j]; ++i) {
        if (!rises[i]) continue;
        const Vec3 d = p.position_m[i] - p.position_m[j];
        const double reach = p.radius_m[i] + p.radius_m[j];
        const bool nearer = (d + Vec3(0, 0, lift_m)).squaredNorm() < d.squaredNorm();
        if (nearer && (d + Vec3(0, 0, lift_m)).squaredNorm() < reach * reach) rises[j] = grew = true;
      }
    }
  }
  return rises;
}

/// Parking places of the grains not yet released: a cubic lattice block above the funnel top, where
/// nothing reaches (a released grain starts lower, at rest); they are fixed there until released.
std::vector<Vec3> parking(const Funnel& f, std::size_t count, double spacing_m) {
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(count))));
  const double base = f.outlet_height_m + f.cone_height_m + f.hopper_height_m + 2.0 * spacing_m;
  const double half = 0.5 * static_cast<double>(side - 1) * spacing_m;
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < count; ++k)
    out.emplace_back(static_cast<double>(k % side) * spacing_m - half,
                     static_cast<double>((k / side) % side) * spacing_m - half,
                     base + static_cast<double>(k / (side * side)) * spacing_m);
  return out;
}

/// The energy ledger across scene rebuilds: integration drift per stretch between rebuilds, and what
/// each rebuild changed (dropped wall and pair contacts, grains released from parking, lifts).
class Ledger {
 public:
  Ledger() = default;
  explicit Ledger(const std::array<double, 3>& state)
      : stretch_start_J_(state[0]), drift_J_(state[1]), rebuilds_J_(state[2]) {}
  [[nodiscard]] std::array<double, 3> state() const { return {stretch_start_J_, drift_J_, rebuilds_J_}; }
  /// Replaces the scene; returns the ledger change the rebuild made (before - after).
  double swap(std::unique_ptr<dem::Simulation>& sim, std::unique_ptr<dem::Simulation> next) {
    const double before = sim->energies().balance();
    drift_J_ += std::abs(before - stretch_start_J_);
    sim = std::move(next);
    stretch_start_J_ = sim->energies().balance();
    rebuilds_J_ += stretch_start_J_ - before;
    return before - stretch_start_J_;
  }
  [[nodiscard]] double drift_J(const dem::Simulation& sim) const {
    return drift_J_ + std::abs(sim.energies().balance() - stretch_start_J_);
  }
  /// Signed drift so far: the balance less what the rebuilds changed.
  [[nodiscard]] double signed_drift_J(const dem::Simulation& sim) const {
    return sim.energies().balance() - rebuilds_J_;
  }

 private:
  double stretch_start_J_ = 0;  // the ledger starts at zero: grains at rest, no contacts
  double drift_J_ = 0;
  double rebuilds_J_ = 0;  // sum of after - before over the rebuilds
};

}  // namespace

GrainDraw draw_grains(const SandpileConfig& config) {
  Rng rng(config.seed);
  GrainDraw draw;
  draw.free_radii_m = sample_radii(config.radii, config.free_grains, rng);
  draw.floor = build_rough_floor(config.floor_radius_m, config.radii.min_m, config.radii.max_m,
                                 [&] { return config.radii.quantile(rng.uniform01()); });
  return draw;
}

std::vector<Vec3> release_sites(Funnel& funnel, double radius_max_m, double gap, int layers) {
  const double spacing = 2.0 * radius_max_m * (1.0 + gap);
  const double clearance = radius_max_m * (1.0 + gap);
  // Distance to the cone along its normal is (R(z) - rho) cos(alpha), alpha the half-angle.
  const double cos_alpha = std::cos(std::atan2(funnel.top_radius_m - funnel.outlet_radius_m, funnel.cone_height_m));
  const int half_width = static_cast<int>(std::ceil(funnel.top_radius_m / spacing)) + 1;
  std::vector<Vec3> sites;
  for (int layer = 0; layer < layers; ++layer) {
    const double z = funnel.outlet_height_m + clearance + layer * spacing;
    const double shift = (layer % 2) * 0.5 * spacing;
    const bool in_cone = z < funnel.outlet_height_m + funnel.cone_height_m;
    for (int j = -half_width; j <= half_width; ++j)
      for (int i = -half_width; i <= half_width; ++i) {
        const double x = i * spacing + shift, y = j * spacing + shift;
        const double room = funnel_radius_at(funnel, z) - std::hypot(x, y);
        if ((in_cone ? room * cos_alpha : room) >= clearance) sites.emplace_back(x, y, z);
      }
  }
  if (sites.empty()) throw InputError("funnel: no release site fits; widen outlet_radius/top_radius");
  const double top = sites.back().z() + clearance;
  funnel.hopper_height_m = std::max(spacing, top - funnel.outlet_height_m - funnel.cone_height_m);
  return sites;
}

Funnel filled_funnel(const SandpileConfig& config) {
  Funnel funnel = config.funnel;
  release_sites(funnel, config.radii.max_m, config.lattice_gap, config.release_layers);
  return funnel;
}

namespace {

/// The jitter of the release sites has its own stream so the radii do not depend on the funnel.
Rng lattice_rng(const SandpileConfig& c) { return Rng(c.seed ^ 0x5a17d0c0ffeeULL); }

/// Free grains parked (fixed) above the funnel, then the fixed floor spheres.
dem::Particles initial_particles(const SandpileConfig& c, const GrainDraw& draw, const Funnel& funnel) {
  const std::vector<Vec3> parked = parking(funnel, c.free_grains, 2.0 * c.radii.max_m * (1.0 + c.lattice_gap));
  dem::Particles particles;
  const std::size_t n = c.free_grains;
  for (std::size_t i = 0; i < n; ++i)
    particles.add_with_density(static_cast<std::int64_t>(i), parked[i], draw.free_radii_m[i], c.density_kg_m3,
                               pile_material_index, true);
  for (std::size_t k = 0; k < draw.floor.centre_m.size(); ++k)
    // The rigid layer is there "to reduce spreading" (paper §2.1); its material: docs/sandpile.md.
    particles.add_with_density(static_cast<std::int64_t>(n + k), draw.floor.centre_m[k], draw.floor.radius_m[k],
                               c.density_kg_m3,
                               c.floor_of_ground_material ? ground_material_index : pile_material_index, true);
  return particles;
}

/// One build: the scene, the metering of the parked grains and the record.
class Builder {
 public:
  Builder(const SandpileConfig& c, const BuildProgress& progress, const BuildCheckpoints& checkpoints)
      : c_(c), progress_(progress), checkpoints_(checkpoints), draw_(draw_grains(c)), jitter_(lattice_rng(c)) {
    sites_ = release_sites(c_.funnel, c_.radii.max_m, c_.lattice_gap, c_.release_layers);
    dem::Particles particles = initial_particles(c_, draw_, c_.funnel);
    parking_base_m_ = particles.position_m.front().z();
    check_steps_ = std::max<std::int64_t>(1, std::llround(c_.settle.check_interval_s / c_.dt_s));
    last_checkpoint_ = std::chrono::steady_clock::now();
    if (checkpoints_.resume_from) {
      restore(*checkpoints_.resume_from, particles);
      return;
    }
    sim_ = make_simulation(particles, c_, true);
    sim_->step(0);  // starts the engine so that its state can be exported
  }

  Sandpile run() {
    if (phase_ == 0) {
      if (!checkpoints_.resume_from) record(0);
      pour();
      remove_funnel();
      phase_ = 1;
    }
    settle();
    pile_.steps = sim_->step_count();
    pile_.final_kinetic_per_grain_J = kinetic_per_grain(*sim_, c_.free_grains);
    const dem::Energies end = sim_->energies();
    pile_.energy_balance_error_J = ledger_.drift_J(*sim_);
    pile_.energy_turnover_J = end.kinetic() + end.dissipated_J + std::abs(end.external_work_J);
    pile_.particles = sim_->particles();
    pile_.contacts = sim_->export_state();
    pile_.floor = std::move(draw_.floor);
    pile_.funnel = c_.funnel;
    return std::move(pile_);
  }

 private:
  void record(int phase) {
    const dem::Energies e = sim_->energies();
    pile_.history.push_back({sim_->time_s(), e.kinetic(), e.kinetic_translational_J, ledger_.signed_drift_J(*sim_),
                             e.dissipated_J, e.external_work_J, phase});
    if (progress_) progress_(sim_->time_s(), phase == 0 ? "pour" : "settle", kinetic_per_grain(*sim_, c_.free_grains));
  }

  [[nodiscard]] double spacing_m() const { return 2.0 * c_.radii.max_m * (1.0 + c_.lattice_gap); }

  /// The scene of a checkpoint: the grains released so far unparked, the funnel
  /// where its lifts left it, the engine's state imported.
  void restore(const BuildCheckpoint& k, dem::Particles particles) {
    phase_ = k.phase;
    sites_ = k.release_sites_m;
    c_.funnel.outlet_height_m = k.outlet_height_m;
    next_parked_ = k.next_parked;
    parking_base_m_ = k.parking_base_m;
    jitter_ = Rng::from_state(k.jitter_state);
    in_funnel_ = k.in_funnel;
    last_progress_s_ = k.last_progress_s;
    below_since_s_ = k.below_since_s;
    ledger_ = Ledger(k.ledger_J);
    pile_ = k.record;
    for (std::size_t i = 0; i < next_parked_; ++i) unpark(particles, i);
    sim_ = make_simulation(particles, c_, phase_ == 0);
    sim_->import_state(k.state);
  }

  /// Between two checks: a checkpoint once the interval of wall time has passed.
  void maybe_checkpoint() {
    if (!(checkpoints_.interval_s > 0) || !checkpoints_.write) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_checkpoint_).count() < checkpoints_.interval_s) return;
    checkpoints_.write({phase_, sim_->export_state(), sites_, c_.funnel.outlet_height_m, next_parked_, parking_base_m_,
                        jitter_.state(), in_funnel_, last_progress_s_, below_since_s_, ledger_.state(), pile_});
    last_checkpoint_ = std::chrono::steady_clock::now();
  }

  /// Releases parked grains into the funnel's clear sites; true if any was released. The parked
  /// grains are moved up first if a release comes within two lattice spacings of them.
  bool release() {
    const auto releases = plan_releases(sim_->particles(), c_.free_grains, next_parked_, sites_, c_, jitter_);
    if (releases.empty()) return false;
    double top = 0;
    for (const Release& r : releases) top = std::max(top, r.site_m.z());
    SceneEdit edit{releases, std::max(0.0, top + 2.0 * spacing_m() - parking_base_m_), 0.0, {}};
    parking_base_m_ += edit.parking_lift_m;
    pile_.release_energy_J += ledger_.swap(sim_, rebuilt(*sim_, c_, true, edit));
    pile_.last_release_time_s = sim_->time_s();
    ++pile_.releases;
    return true;
  }

  /// Top of the resting grains below the funnel. At rest: slower than the impact speed of a fall over the
  /// lattice gap, sqrt(2 g gap r_max), which a grain falling from the outlet exceeds within seconds.
  [[nodiscard]] double pile_top_m() const {
    const double rest_speed = std::sqrt(2.0 * c_.gravity_m_s2 * c_.lattice_gap * c_.radii.max_m);
    return granular::pile_top_m(sim_->particles(), c_.free_grains, c_.funnel, rest_speed);
  }

  /// The pile has grown up to the outlet: its top within a lattice spacing.
  [[nodiscard]] bool pile_at_outlet() const { return pile_top_m() >= c_.funnel.outlet_height_m - spacing_m(); }

  /// The pour stalled because the pile has grown up to the outlet: the funnel (cone, hopper, release
  /// sites) and the parked grains move up by funnel_lift_step, and the grains in the funnel with it
  /// (a wall cannot pass through them); they then flow out onto the pile from that height.
  void lift_funnel() {
    const double lift = c_.funnel_lift_step_m;
    const double top = pile_top_m();
    SceneEdit edit{{}, lift, lift, rising_grains(sim_->particles(), c_.free_grains, c_.funnel, lift)};
    c_.funnel.outlet_height_m += lift;
    for (Vec3& site : sites_) site.z() += lift;
    parking_base_m_ += lift;
    pile_.funnel_lift_energy_J += ledger_.swap(sim_, rebuilt(*sim_, c_, true, edit));
    ++pile_.funnel_lifts;
    spdlog::info(
        "t = {:.1f} s: pile top at {:.3f} m, funnel lifted to an outlet height of {:.3f} m ({} of {} grains "
        "released, {} lifted with it)",
        sim_->time_s(), top, c_.funnel.outlet_height_m, next_parked_, c_.free_grains,
        std::count(edit.rises.begin(), edit.rises.end(), 1));
  }

  /// Funnel in place: grains are metered into its clear release sites until every grain is released
  /// and the funnel has drained. When the pour makes no progress (no release, no change of the number
  /// in the funnel) for lift_stall_time and the pile has reached the outlet, the funnel is lifted. No
  /// progress for pour_stall_time with the pile below the outlet means an arch holds the funnel's
  /// contents: once every grain is released the funnel is removed (its contents slump onto the pile),
  /// before that it is an error.
  void pour() {
    const std::size_t n = c_.free_grains;
    std::size_t& in_funnel = in_funnel_;
    double& last_progress_s = last_progress_s_;
    for (;;) {
      maybe_checkpoint();
      if (release()) last_progress_s = sim_->time_s();
      sim_->step(check_steps_);
      record(0);
      if (sim_->time_s() >= c_.settle.max_time_s) throw not_settled(kinetic_per_grain(*sim_, n));
      const std::size_t now_in_funnel = grains_in_funnel(sim_->particles(), n, c_.funnel);
      if (next_parked_ == n && now_in_funnel == 0) {
        pile_.pour_end = "all grains released and the funnel drained";
        break;
      }
      if (now_in_funnel != in_funnel) last_progress_s = sim_->time_s();
      in_funnel = now_in_funnel;
      const double stalled_s = sim_->time_s() - last_progress_s;
      if (stalled_s >= c_.lift_stall_time_s && pile_at_outlet()) {
        lift_funnel();
        last_progress_s = sim_->time_s();
      } else if (stalled_s >= c_.pour_stall_time_s) {
        if (next_parked_ < n) throw blocked();
        pile_.pour_end = fmt::format("all grains released, {} held in the funnel by an arch above the pile", in_funnel);
        break;
      }
    }
    pile_.pour_end +=
        fmt::format(", after {} lifts (outlet at {:.4f} m)", pile_.funnel_lifts, c_.funnel.outlet_height_m);
    pile_.released_through_funnel = next_parked_;
    pile_.pour_end_time_s = sim_->time_s();
  }

  void remove_funnel() { pile_.funnel_removal_energy_J = ledger_.swap(sim_, rebuilt(*sim_, c_, false, {})); }

  /// Funnel removed: the pile settles when the kinetic energy per grain stays below the threshold for
  /// the hold time.
  void settle() {
    double& below_since = below_since_s_;
    for (;;) {
      maybe_checkpoint();
      sim_->step(check_steps_);
      record(1);
      const double per_grain = kinetic_per_grain(*sim_, c_.free_grains);
      if (per_grain >= c_.settle.kinetic_energy_per_grain_J) {
        below_since = -1;
      } else if (below_since < 0) {
        below_since = sim_->time_s();
      }
      if (below_since >= 0 && sim_->time_s() - below_since >= c_.settle.hold_time_s) break;
      if (sim_->time_s() >= c_.settle.max_time_s) throw not_settled(per_grain);
    }
    pile_.settled_time_s = sim_->time_s();
  }

  /// The pour stalled with the pile below the outlet: something in the funnel blocks it, and lifting
  /// would not help.
  [[nodiscard]] NumericalError blocked() const {
    const double top = pile_top_m();
    return NumericalError(fmt::format(
        "sandpile pour stalled at t = {:.1f} s with the pile top at {:.4f} m, more than a lattice spacing below the "
        "outlet at {:.4f} m: an arch blocks the funnel ({} of {} grains released); widen outlet_radius",
        sim_->time_s(), top, c_.funnel.outlet_height_m, next_parked_, c_.free_grains));
  }

  [[nodiscard]] NumericalError not_settled(double per_grain) const {
    return NumericalError(fmt::format(
        "sandpile did not settle within max_time = {} s: kinetic energy per grain {:.3e} J at t = {:.1f} s, "
        "threshold {:.3e} J held for {} s, {} of {} grains released; raise max_time, or check the material (a "
        "frictionless pile on a too small floor keeps spreading)",
        c_.settle.max_time_s, per_grain, sim_->time_s(), c_.settle.kinetic_energy_per_grain_J, c_.settle.hold_time_s,
        next_parked_, c_.free_grains));
  }

  SandpileConfig c_;
  BuildProgress progress_;
  BuildCheckpoints checkpoints_;
  std::chrono::steady_clock::time_point last_checkpoint_;
  int phase_ = 0;
  std::size_t in_funnel_ = 0;   ///< grains in the funnel at the last check
  double last_progress_s_ = 0;  ///< last release or change of the funnel's contents
  double below_since_s_ = -1;   ///< settling: below the threshold since (−1: not)
  GrainDraw draw_;
  Rng jitter_;
  std::vector<Vec3> sites_;
  std::unique_ptr<dem::Simulation> sim_;
  std::int64_t check_steps_ = 1;
  std::size_t next_parked_ = 0;
  double parking_base_m_ = 0;  ///< lowest centre of a parked grain
  Ledger ledger_;
  Sandpile pile_;
};

}  // namespace

Sandpile build_sandpile(const SandpileConfig& config, const BuildProgress& progress,
                        const BuildCheckpoints& checkpoints) {
  return Builder(config, progress, checkpoints).run();
}

}  // namespace tidepile::granular
