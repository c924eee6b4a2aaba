#include "quiescence.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <unordered_map>
#include <vector>

#include "tidepile/dem/particles.hpp"

namespace tidepile::local::detail {

namespace {

using Index = std::size_t;
using Mask = std::vector<std::uint8_t>;
using RowCopy = std::pair<MatN3*, const MatN3*>;  ///< rows to set, rows to take them from

/// Steps between two applications of the settle's damping after a wake (γ dt per application ≪ 1).
constexpr std::int64_t settle_damping_every_steps = 16;

double kinetic_J(const dem::Particles& p, Index i) {
  return 0.5 * (p.mass_kg[i] * p.velocity_m_s[i].squaredNorm() + p.inertia_kg_m2[i] * p.spin_rad_s[i].squaredNorm());
}

bool within_reach(const dem::Particles& p, Index i, Index j, double gap_m) {
  const double reach = p.radius_m[i] + p.radius_m[j] + gap_m;
  return (p.position_m[j] - p.position_m[i]).squaredNorm() < reach * reach;
}

/// The particles outside `member` (free grains only, or any) within touching reach (r_i + r_j +
/// gap) of one of `of`, ascending. The local scene is not periodic: plain distances.
std::vector<Index> reached_from(const dem::Particles& p, const std::vector<Index>& of, const Mask& member,
                                bool free_only, double gap_m) {
  Mask found(p.size(), 0);
  for (const Index i : of)
    for (Index j = 0; j < p.size(); ++j)
      if (!member[j] && !found[j] && !(free_only && p.fixed[j]) && within_reach(p, i, j, gap_m)) found[j] = 1;
  std::vector<Index> out;
  for (Index j = 0; j < p.size(); ++j)
    if (found[j]) out.push_back(j);
  return out;
}

/// `seeds` with `rings` rings of their free neighbours, as a mask over the scene.
Mask with_rings(const dem::Particles& p, const std::vector<Index>& seeds, int rings, double gap_m, Mask in) {
  std::vector<Index> frontier = seeds;
  for (const Index i : seeds) in[i] = 1;
  for (int r = 0; r < rings && !frontier.empty(); ++r) {
    frontier = reached_from(p, frontier, in, true, gap_m);
    for (const Index j : frontier) in[j] = 1;
  }
  return in;
}

std::vector<Index> indices_of(const Mask& m) {
  std::vector<Index> out;
  for (Index i = 0; i < m.size(); ++i)
    if (m[i]) out.push_back(i);
  return out;
}

void set_row(MatN3& m, Index row, const MatN3& from, Index from_row) {
  if (m.rows() > 0) m.row(static_cast<Eigen::Index>(row)) = from.row(static_cast<Eigen::Index>(from_row));
}

/// Contact histories of a restart state, row by row (pairs or walls alike).
struct Histories {
  std::vector<std::int64_t> a, b;  ///< pair: ids p, q; wall: wall index, particle id
  std::vector<Vec3> spring, rolling;
  void add(std::int64_t x, std::int64_t y, const MatN3& s, const MatN3& r, Eigen::Index row) {
    a.push_back(x);
    b.push_back(y);
    spring.emplace_back(s.row(row).transpose());
    rolling.emplace_back(r.rows() == s.rows() ? Vec3(r.row(row).transpose()) : Vec3::Zero());
  }
  static MatN3 rows(const std::vector<Vec3>& v) {
    MatN3 m(static_cast<Eigen::Index>(v.size()), 3);
    for (Index k = 0; k < v.size(); ++k) m.row(static_cast<Eigen::Index>(k)) = v[k].transpose();
    return m;
  }
};

Histories pairs_of(const dem::RestartState& r, const auto& keep) {
  Histories h;
  for (Index c = 0; c < r.pair_id_p.size(); ++c)
    if (keep(r.pair_id_p[c], r.pair_id_q[c]))
      h.add(r.pair_id_p[c], r.pair_id_q[c], r.pair_tangential_spring_m, r.pair_rolling_spring_rad,
            static_cast<Eigen::Index>(c));
  return h;
}

Histories walls_of(const dem::RestartState& r, const auto& keep) {
  Histories h;
  for (Index c = 0; c < r.wall_index.size(); ++c)
    if (keep(r.wall_particle_id[c]))
      h.add(r.wall_index[c], r.wall_particle_id[c], r.wall_tangential_spring_m, r.wall_rolling_spring_rad,
            static_cast<Eigen::Index>(c));
  return h;
}

void set_pairs(dem::RestartState& r, Histories h) {
  r.pair_id_p = std::move(h.a);
  r.pair_id_q = std::move(h.b);
  r.pair_tangential_spring_m = Histories::rows(h.spring);
  r.pair_rolling_spring_rad = Histories::rows(h.rolling);
}

void set_walls(dem::RestartState& r, Histories h) {
  r.wall_index = std::move(h.a);
  r.wall_particle_id = std::move(h.b);
  r.wall_tangential_spring_m = Histories::rows(h.spring);
  r.wall_rolling_spring_rad = Histories::rows(h.rolling);
}

Histories joined(Histories x, const Histories& y) {
  x.a.insert(x.a.end(), y.a.begin(), y.a.end());
  x.b.insert(x.b.end(), y.b.begin(), y.b.end());
  x.spring.insert(x.spring.end(), y.spring.begin(), y.spring.end());
  x.rolling.insert(x.rolling.end(), y.rolling.begin(), y.rolling.end());
  return x;
}

/// Grain quiescence's scene: the moving grains, and every particle they can touch held fixed
/// (frozen grains as if infinitely heavy, like the floor). Made from the whole scene's state, in
/// which the frozen grains are first brought to rest (their kinetic energy, below the grain level,
/// booked as dissipated), and merged back into it.
class SubScene {
 public:
  SubScene(const dem::Simulation& whole, const Mask& frozen, const Quiescence& q) : base_(whole.export_state()) {
    const dem::Particles& p = whole.particles();
    moving_.assign(p.size(), 0);
    for (Index i = 0; i < p.size(); ++i) {
      if (frozen[i]) bring_to_rest(kinetic_J(p, i), i);
      moving_[i] = !p.fixed[i] && !frozen[i];
    }
    const std::vector<Index> moving = indices_of(moving_);
    // every particle a moving grain can reach before it strays (strayed()) stands in this scene
    margin_m_ = reach_margin_m(p);
    const std::vector<Index> held = reached_from(p, moving, moving_, false, margin_m_);
    std::vector<Index> order = moving;
    order.insert(order.end(), held.begin(), held.end());
    dem::Particles part = dem::reordered(p, order);
    for (Index k = moving.size(); k < order.size(); ++k) {
      part.fixed[k] = 1;
      part.inv_mass_1_kg[k] = 0;
      part.inv_inertia_1_kg_m2[k] = 0;
    }
    const std::vector<Index> engine = dem::engine_order(part);
    part = dem::reordered(part, engine);
    for (const Index k : engine) whole_of_.push_back(order[k]);
    for (Index k = 0; k < whole_of_.size(); ++k) {
      part.velocity_m_s[k] = base_.velocity_m_s.row(static_cast<Eigen::Index>(whole_of_[k])).transpose();
      part.spin_rad_s[k] = base_.spin_rad_s.row(static_cast<Eigen::Index>(whole_of_[k])).transpose();
    }
    sim_ = q.make_scene(std::move(part));
    sim_->import_state(own_state());
    sim_->refresh_forces();
    const dem::Particles& own = sim_->particles();
    for (Index k = 0; k < whole_of_.size(); ++k) {
      if (moving_[whole_of_[k]]) moving_here_.push_back(k);
      if (frozen[whole_of_[k]]) frozen_here_.push_back(k);
    }
    for (const Index k : moving_here_) start_m_.push_back(own.position_m[k]);
  }

  /// This scene's indices of its moving grains, ascending.
  [[nodiscard]] const std::vector<Index>& moving_here() const { return moving_here_; }
  /// Whether moving grain k (this scene's index) touches a frozen grain now.
  [[nodiscard]] bool touches_frozen(Index k) const {
    const dem::Particles& own = sim_->particles();
    return std::any_of(frozen_here_.begin(), frozen_here_.end(),
                       [&](Index h) { return within_reach(own, k, h, sim_->config().skin_m); });
  }
  /// Whether a moving grain has moved so far that it could reach a particle this scene lacks.
  [[nodiscard]] bool strayed() const {
    const dem::Particles& own = sim_->particles();
    for (Index n = 0; n < moving_here_.size(); ++n)
      if ((own.position_m[moving_here_[n]] - start_m_[n]).norm() > 0.5 * margin_m_) return true;
    return false;
  }

  [[nodiscard]] dem::Simulation& sim() const { return *sim_; }
  /// The whole scene's index of each of this scene's particles.
  [[nodiscard]] const std::vector<Index>& whole_of() const { return whole_of_; }
  [[nodiscard]] const Mask& moving_mask() const { return moving_; }

  /// The whole scene takes this scene's grains, their springs and ledgers; its forces are
  /// evaluated afresh (a frozen grain's changed with its moving neighbours).
  void merge_into(dem::Simulation& whole) const {
    const dem::RestartState s = sim_->export_state();
    dem::RestartState m = base_;
    m.step = s.step;
    for (Index k = 0; k < whole_of_.size(); ++k) {
      const Index i = whole_of_[k];
      if (moving_[i]) {
        for (auto [to, from] : std::initializer_list<RowCopy>{
                 {&m.position_m, &s.position_m}, {&m.velocity_m_s, &s.velocity_m_s}, {&m.spin_rad_s, &s.spin_rad_s}})
          set_row(*to, i, *from, k);
      }
      m.dissipated_J(static_cast<Eigen::Index>(i)) = s.dissipated_J(static_cast<Eigen::Index>(k));
      m.external_work_J(static_cast<Eigen::Index>(i)) = s.external_work_J(static_cast<Eigen::Index>(k));
    }
    const auto& index = index_of_id();
    const auto still = [&](std::int64_t id) { return !moving_[index.at(id)]; };
    set_pairs(m, joined(pairs_of(base_, [&](std::int64_t a, std::int64_t b) { return still(a) && still(b); }),
                        pairs_of(s, [](std::int64_t, std::int64_t) { return true; })));
    set_walls(m, joined(walls_of(base_, still), walls_of(s, [](std::int64_t) { return true; })));
    whole.import_state(m);
    whole.refresh_forces();
  }

 private:
  /// The gap within which particles join the scene: the largest free grain's radius.
  static double reach_margin_m(const dem::Particles& p) {
    double r = 0;
    for (Index i = 0; i < p.size(); ++i)
      if (!p.fixed[i]) r = std::max(r, p.radius_m[i]);
    return r;
  }

  /// A frozen grain's motion (the whole scene's, which base_ holds) is booked as dissipated.
  void bring_to_rest(double kinetic_J, Index i) {
    const auto row = static_cast<Eigen::Index>(i);
    base_.dissipated_J(row) += kinetic_J;
    base_.velocity_m_s.row(row).setZero();
    base_.spin_rad_s.row(row).setZero();
  }

  const std::unordered_map<std::int64_t, Index>& index_of_id() const {
    if (index_.empty())
      for (Index i = 0; i < base_.id.size(); ++i) index_.emplace(base_.id[i], i);
    return index_;
  }

  /// The whole state restricted to this scene: its particles' rows, the springs of its pairs that
  /// hold a moving grain (those it lists) and of its moving grains' walls.
  [[nodiscard]] dem::RestartState own_state() const {
    const dem::RestartState& b = base_;
    dem::RestartState r;
    r.step = b.step;
    const auto n = static_cast<Eigen::Index>(whole_of_.size());
    for (MatN3* m :
         {&r.position_m, &r.velocity_m_s, &r.spin_rad_s, &r.contact_force_N, &r.torque_Nm, &r.external_force_N})
      m->resize(n, 3);
    r.friction_torque_Nm.resize(b.friction_torque_Nm.rows() > 0 ? n : 0, 3);
    r.dissipated_J.resize(n);
    r.external_work_J.resize(n);
    for (Index k = 0; k < whole_of_.size(); ++k) {
      const Index i = whole_of_[k];
      r.id.push_back(b.id[i]);
      for (auto [to, from] : std::initializer_list<RowCopy>{{&r.position_m, &b.position_m},
                                                            {&r.velocity_m_s, &b.velocity_m_s},
                                                            {&r.spin_rad_s, &b.spin_rad_s},
                                                            {&r.contact_force_N, &b.contact_force_N},
                                                            {&r.torque_Nm, &b.torque_Nm},
                                                            {&r.external_force_N, &b.external_force_N},
                                                            {&r.friction_torque_Nm, &b.friction_torque_Nm}})
        set_row(*to, k, *from, i);
      r.dissipated_J(static_cast<Eigen::Index>(k)) = b.dissipated_J(static_cast<Eigen::Index>(i));
      r.external_work_J(static_cast<Eigen::Index>(k)) = b.external_work_J(static_cast<Eigen::Index>(i));
    }
    Mask here(base_.id.size(), 0);
    for (const Index i : whole_of_) here[i] = 1;
    const auto& index = index_of_id();
    set_pairs(r, pairs_of(b, [&](std::int64_t a, std::int64_t c) {
                const Index i = index.at(a), j = index.at(c);
                return here[i] && here[j] && (moving_[i] || moving_[j]);
              }));
    set_walls(r, walls_of(b, [&](std::int64_t id) { return moving_[index.at(id)] != 0; }));
    return r;
  }

  dem::RestartState base_;
  Mask moving_;                                   ///< per whole-scene particle
  std::vector<Index> whole_of_;                   ///< this scene's particle k is the whole scene's whole_of_[k]
  std::vector<Index> moving_here_, frozen_here_;  ///< this scene's indices of its moving and held frozen grains
  std::vector<Vec3> start_m_;                     ///< the moving grains' positions when this scene was made
  double margin_m_ = 0;
  std::unique_ptr<dem::Simulation> sim_;
  mutable std::unordered_map<std::int64_t, Index> index_;
};

/// The stepping of one call of advance_quiescent.
class Stepper {
 public:
  Stepper(dem::Simulation& whole, const Quiescence& q, SleepState& sleep, const frames::ForcingClock& clock,
          const frames::SiteInterpolant& forcing)
      : whole_(whole), q_(q), sleep_(sleep), clock_(clock), forcing_(forcing) {
    const dem::Particles& p = whole.particles();
    for (Index i = 0; i < p.size(); ++i) free_ += p.fixed[i] ? 0 : 1;
    grain_level_J_ = q.grain_kinetic_energy_J > 0
                         ? q.grain_kinetic_energy_J
                         : q.kinetic_energy_J / static_cast<double>(std::max<std::size_t>(free_, 1));
    if (sleep_.grain_quiet_looks.size() != p.size()) sleep_.grain_quiet_looks.assign(p.size(), 0);
  }

  void advance_to(std::int64_t target) {
    if (!sleep_.frozen.empty()) sub_ = std::make_unique<SubScene>(whole_, sleep_.frozen, q_);
    while (now() < target) {
      if (sleep_.asleep) {
        doze(target);
        continue;
      }
      const std::int64_t n = std::min(q_.sample_every_steps, target - now());
      if (sub_) {
        sub_->sim().step(n);
        sleep_.moving_grain_steps += static_cast<double>(n * static_cast<std::int64_t>(sub_->moving_here().size()));
        look_at_moving_grains();
      } else {
        step_whole(n);
        sleep_.moving_grain_steps += static_cast<double>(n * static_cast<std::int64_t>(free_));
        look_at_pile();
      }
    }
    if (sub_) sub_->merge_into(whole_);  // the record sees the whole pile; sleep_.frozen stays
  }

 private:
  /// Integrates the whole pile n steps; the look after a wake settles the grains that stood still.
  void step_whole(std::int64_t n) {
    if (settling_.empty()) return whole_.step(n);
    for (std::int64_t done = 0; done < n; done += settle_damping_every_steps) {
      const std::int64_t chunk = std::min(settle_damping_every_steps, n - done);
      whole_.step(chunk);
      whole_.damp_motion(std::exp(-q_.wake_damping_1_s * whole_.config().dt_s * static_cast<double>(chunk)), settling_);
    }
    settling_.clear();
  }
  /// The grains that stood still (`still`, per particle) are settled in the next look, but for
  /// those within `rings` of a grain that moved (`moved`). (At a thaw, the moving set with
  /// halo_rings: damping the grains just outside it ended the full window's post-perigee swing at
  /// +82 min, docs/local.md.)
  void settle(Mask still, const std::vector<Index>& moved, int rings) {
    if (q_.wake_damping_1_s <= 0) return;
    const Mask near = with_rings(whole_.particles(), moved, rings, whole_.config().skin_m, Mask(still.size(), 0));
    for (Index i = 0; i < still.size(); ++i) still[i] = still[i] && !near[i];
    settling_ = std::move(still);
  }

  [[nodiscard]] std::int64_t now() const { return sub_ ? sub_->sim().step_count() : whole_.step_count(); }
  [[nodiscard]] double forcing_time() const {
    return clock_.forcing_time(static_cast<double>(now()) * whole_.config().dt_s);
  }
  /// Whether the effective gravity at forcing time tf differs from its value when the pile fell
  /// asleep, or grains were frozen, by more than wake_change of that value's magnitude.
  [[nodiscard]] bool forcing_moved(double tf) const {
    const Vec3 then = forcing_.at(sleep_.asleep_since_forcing_time_s).effective;
    return (forcing_.at(tf).effective - then).norm() > q_.wake_change * then.norm();
  }

  /// Skips steps, looking at the forcing every wake_probe_s, up to the first that wakes the pile or
  /// `target`.
  void doze(std::int64_t target) {
    const double dt = whole_.config().dt_s;
    const std::int64_t from = now();
    const std::int64_t probe = std::max<std::int64_t>(1, std::llround(q_.wake_probe_s / dt));
    std::int64_t wake = from + probe;
    while (wake < target && !forcing_moved(clock_.forcing_time(static_cast<double>(wake) * dt))) wake += probe;
    wake = std::min(wake, target);
    whole_.sleep_steps(wake - from);
    sleep_.slept_steps += wake - from;
    if (wake < target) {
      spdlog::debug("quiescence: the pile wakes at step {}", wake);
      sleep_.asleep = false;
      // a grain still loud when the pile fell asleep (an instability below the pile's level) is not
      // settled: its growth goes on from where the nap paused it
      const dem::Particles& p = whole_.particles();
      Mask still(p.size(), 0);
      for (Index i = 0; i < p.size(); ++i) still[i] = !p.fixed[i] && sleep_.grain_quiet_looks[i] >= q_.quiet_looks;
      settle(std::move(still), {}, 0);
      start_counting_again();
    }
  }

  /// Counts grain i's quiet looks; true while it is loud (not quiet at one of the last quiet_looks).
  bool count(Index i, double kinetic) {
    std::int64_t& quiet = sleep_.grain_quiet_looks[i];
    quiet = kinetic > grain_level_J_ ? 0 : quiet + 1;
    return quiet < q_.quiet_looks;
  }
  /// Counts the pile's quiet looks; true once it has been quiet at quiet_looks looks in a row. (A
  /// loud grain does not keep a quiet pile awake: tried, it kept a quarter of the pile moving in
  /// sub-scenes after every wake and cost 1.4x the wall time for no better events, docs/local.md.)
  bool pile_at_rest(double kinetic) {
    sleep_.pile_quiet_looks = kinetic > q_.kinetic_energy_J ? 0 : sleep_.pile_quiet_looks + 1;
    return sleep_.pile_quiet_looks >= q_.quiet_looks;
  }
  void start_counting_again() {
    std::fill(sleep_.grain_quiet_looks.begin(), sleep_.grain_quiet_looks.end(), 0);
    sleep_.pile_quiet_looks = 0;
  }

  void look_at_pile() {
    const dem::Particles& p = whole_.particles();
    double kinetic = 0;
    std::vector<Index> loud;
    for (Index i = 0; i < p.size(); ++i) {
      if (p.fixed[i]) continue;
      const double k = kinetic_J(p, i);
      kinetic += k;
      if (count(i, k)) loud.push_back(i);
    }
    spdlog::trace("quiescence: look at step {}: the pile {:.3g} J, {} grains loud", now(), kinetic, loud.size());
    if (pile_at_rest(kinetic)) return fall_asleep();
    if (!q_.make_scene || loud.empty() || static_cast<double>(loud.size()) > max_moving()) return;
    const Mask moving = with_rings(p, loud, q_.halo_rings, whole_.config().skin_m, Mask(p.size(), 0));
    if (static_cast<double>(std::count(moving.begin(), moving.end(), 1)) > max_moving()) return;
    sleep_.asleep_since_forcing_time_s = forcing_time();
    freeze_all_but(moving);
  }

  void look_at_moving_grains() {
    if (forcing_moved(forcing_time())) return thaw();
    const dem::Particles& p = sub_->sim().particles();
    double kinetic = 0;
    std::vector<Index> loud_rim;  // loud grains that touch a frozen one
    for (const Index k : sub_->moving_here()) {
      const Index i = sub_->whole_of()[k];
      const double e = kinetic_J(p, k);
      kinetic += e;
      count(i, e);
      if (e > grain_level_J_ && sub_->touches_frozen(k)) loud_rim.push_back(i);
    }
    if (pile_at_rest(kinetic)) {
      merge();
      return fall_asleep();
    }
    if (!loud_rim.empty()) return grow_around(loud_rim);
    if (sub_->strayed()) remake();
  }

  /// The same grains move in a scene made afresh around where they are now.
  void remake() {
    spdlog::debug("grain quiescence: a grain strayed at step {}", now());
    const Mask frozen = sleep_.frozen;
    sub_->merge_into(whole_);
    sub_ = std::make_unique<SubScene>(whole_, frozen, q_);
  }

  [[nodiscard]] double max_moving() const { return q_.max_moving_fraction * static_cast<double>(free_); }

  void freeze_all_but(const Mask& moving) {
    const dem::Particles& p = whole_.particles();
    spdlog::debug("grain quiescence: {} grains move at step {}", std::count(moving.begin(), moving.end(), 1), now());
    sleep_.frozen.assign(p.size(), 0);
    for (Index i = 0; i < p.size(); ++i) sleep_.frozen[i] = !p.fixed[i] && !moving[i];
    sub_ = std::make_unique<SubScene>(whole_, sleep_.frozen, q_);
  }
  /// Merges the moving grains back: the whole scene alone again.
  void merge() {
    sub_->merge_into(whole_);
    sub_.reset();
    sleep_.frozen.clear();
  }
  /// Motion reached the rim: the moving set grows by rings around it, or the whole pile thaws.
  void grow_around(const std::vector<Index>& loud_rim) {
    const Mask before = sub_->moving_mask();
    merge();
    const Mask moving = with_rings(whole_.particles(), loud_rim, q_.halo_rings, whole_.config().skin_m, before);
    if (static_cast<double>(std::count(moving.begin(), moving.end(), 1)) > max_moving()) {
      spdlog::debug("grain quiescence: the moving set outgrew its bound at step {}", now());
      return start_counting_again();
    }
    freeze_all_but(moving);
  }
  void thaw() {
    spdlog::debug("grain quiescence: the pile thaws at step {}", now());
    Mask still = sleep_.frozen;
    const std::vector<Index> moved = indices_of(sub_->moving_mask());
    merge();
    settle(std::move(still), moved, q_.halo_rings);
    start_counting_again();
  }
  void fall_asleep() {
    spdlog::debug("quiescence: the pile falls asleep at step {}", now());
    sleep_.asleep = true;
    sleep_.asleep_since_forcing_time_s = forcing_time();
    ++sleep_.naps;
  }

  dem::Simulation& whole_;
  const Quiescence& q_;
  SleepState& sleep_;
  const frames::ForcingClock& clock_;
  const frames::SiteInterpolant& forcing_;
  std::size_t free_ = 0;
  double grain_level_J_ = 0;
  std::unique_ptr<SubScene> sub_;
  Mask settling_;  ///< the grains the next whole-pile look settles (empty: none)
};

}  // namespace

void advance_quiescent(dem::Simulation& sim, std::int64_t target, const Quiescence& q, SleepState& sleep,
                       const frames::ForcingClock& clock, const frames::SiteInterpolant& forcing) {
  if (q.kinetic_energy_J <= 0) return sim.step(target - sim.step_count());
  Stepper(sim, q, sleep, clock, forcing).advance_to(target);
}

}  // namespace tidepile::local::detail
