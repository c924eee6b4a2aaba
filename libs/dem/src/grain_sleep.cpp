#include "tidepile/dem/grain_sleep.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include "bins.hpp"
#include "tidepile/dem/particles.hpp"

namespace tidepile::dem {

namespace {

using Index = std::size_t;
using detail::Bins;
using detail::largest_radius_m;
using RowCopy = std::pair<MatN3*, const MatN3*>;  ///< rows to set, rows to take them from

}  // namespace

std::size_t free_grain_count(const Particles& p) {
  return static_cast<std::size_t>(std::count(p.fixed.begin(), p.fixed.end(), 0));
}

double felt_kinetic_J(const Particles& p, Index i, const Vec3& free_spin) {
  return 0.5 * (p.mass_kg[i] * p.velocity_m_s[i].squaredNorm() +
                p.inertia_kg_m2[i] * (p.spin_rad_s[i] - free_spin).squaredNorm());
}

// ω − (+0) is ω to the bit: the same value as without free spins
double kinetic_J(const Particles& p, Index i) { return felt_kinetic_J(p, i, Vec3::Zero()); }

bool within_reach(const Particles& p, Index i, Index j, double gap_m) {
  const double reach = p.radius_m[i] + p.radius_m[j] + gap_m;
  return (p.position_m[j] - p.position_m[i]).squaredNorm() < reach * reach;
}

std::vector<Index> reached_from(const Particles& p, const std::vector<Index>& of, const Mask& member, bool free_only,
                                double gap_m) {
  Mask found(p.size(), 0);
  if (!of.empty()) {
    // two largest radii and the gap: every pair within reach shares a cube or touches a neighbour's
    const Bins bins(p, 2.0 * largest_radius_m(p, false) + gap_m);
    for (const Index i : of)
      bins.around(p.position_m[i], [&](Index j) {
        if (!member[j] && !found[j] && !(free_only && p.fixed[j]) && within_reach(p, i, j, gap_m)) found[j] = 1;
      });
  }
  return indices_of(found);
}

Mask with_rings(const Particles& p, const std::vector<Index>& seeds, int rings, double gap_m, Mask in) {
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

namespace {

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

Histories pairs_of(const RestartState& r, const auto& keep) {
  Histories h;
  for (Index c = 0; c < r.pair_id_p.size(); ++c)
    if (keep(r.pair_id_p[c], r.pair_id_q[c]))
      h.add(r.pair_id_p[c], r.pair_id_q[c], r.pair_tangential_spring_m, r.pair_rolling_spring_rad,
            static_cast<Eigen::Index>(c));
  return h;
}

Histories walls_of(const RestartState& r, const auto& keep) {
  Histories h;
  for (Index c = 0; c < r.wall_index.size(); ++c)
    if (keep(r.wall_particle_id[c]))
      h.add(r.wall_index[c], r.wall_particle_id[c], r.wall_tangential_spring_m, r.wall_rolling_spring_rad,
            static_cast<Eigen::Index>(c));
  return h;
}

void set_pairs(RestartState& r, Histories h) {
  r.pair_id_p = std::move(h.a);
  r.pair_id_q = std::move(h.b);
  r.pair_tangential_spring_m = Histories::rows(h.spring);
  r.pair_rolling_spring_rad = Histories::rows(h.rolling);
}

void set_walls(RestartState& r, Histories h) {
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

}  // namespace

SubScene::SubScene(const Simulation& whole, const Mask& frozen, const SceneFactory& make_scene,
                   const std::vector<Vec3>& kept_spin)
    : base_(whole.export_state()) {
  const Particles& p = whole.particles();
  moving_.assign(p.size(), 0);
  for (Index i = 0; i < p.size(); ++i) {
    if (frozen[i]) bring_to_rest(p, i, kept_spin.empty() ? Vec3::Zero() : kept_spin[i]);
    moving_[i] = !p.fixed[i] && !frozen[i];
  }
  const std::vector<Index> moving = indices_of(moving_);
  // every particle a moving grain can reach before it strays (strayed()) stands in this scene: the
  // gap within which they join is the largest free grain's radius
  margin_m_ = largest_radius_m(p, true);
  const std::vector<Index> held = reached_from(p, moving, moving_, false, margin_m_);
  std::vector<Index> order = moving;
  order.insert(order.end(), held.begin(), held.end());
  Particles part = reordered(p, order);
  for (Index k = moving.size(); k < order.size(); ++k) {
    part.fixed[k] = 1;
    part.inv_mass_1_kg[k] = 0;
    part.inv_inertia_1_kg_m2[k] = 0;
  }
  const std::vector<Index> engine = engine_order(part);
  part = reordered(part, engine);
  for (const Index k : engine) whole_of_.push_back(order[k]);
  for (Index k = 0; k < whole_of_.size(); ++k) {
    part.velocity_m_s[k] = base_.velocity_m_s.row(static_cast<Eigen::Index>(whole_of_[k])).transpose();
    part.spin_rad_s[k] = base_.spin_rad_s.row(static_cast<Eigen::Index>(whole_of_[k])).transpose();
  }
  sim_ = make_scene(std::move(part));
  sim_->import_state(own_state());
  sim_->refresh_forces();
  const Particles& own = sim_->particles();
  for (Index k = 0; k < whole_of_.size(); ++k) {
    if (moving_[whole_of_[k]]) moving_here_.push_back(k);
    if (frozen[whole_of_[k]]) frozen_here_.push_back(k);
  }
  for (const Index k : moving_here_) start_m_.push_back(own.position_m[k]);
}

bool SubScene::touches_frozen(Index k) const {
  const Particles& own = sim_->particles();
  return std::any_of(frozen_here_.begin(), frozen_here_.end(),
                     [&](Index h) { return within_reach(own, k, h, sim_->config().skin_m); });
}

bool SubScene::strayed() const {
  const Particles& own = sim_->particles();
  for (Index n = 0; n < moving_here_.size(); ++n)
    if ((own.position_m[moving_here_[n]] - start_m_[n]).norm() > 0.5 * margin_m_) return true;
  return false;
}

void SubScene::merge_into(Simulation& whole) const {
  const RestartState s = sim_->export_state();
  RestartState m = base_;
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

/// A frozen grain's motion but its kept spin (the whole scene's, which base_ holds) is booked as
/// dissipated.
void SubScene::bring_to_rest(const Particles& p, Index i, const Vec3& kept_spin) {
  const auto row = static_cast<Eigen::Index>(i);
  base_.dissipated_J(row) += felt_kinetic_J(p, i, kept_spin);
  base_.velocity_m_s.row(row).setZero();
  base_.spin_rad_s.row(row) = kept_spin.transpose();
}

const std::unordered_map<std::int64_t, Index>& SubScene::index_of_id() const {
  if (index_.empty())
    for (Index i = 0; i < base_.id.size(); ++i) index_.emplace(base_.id[i], i);
  return index_;
}

/// The whole state restricted to this scene: its particles' rows, the springs of its pairs that
/// hold a moving grain (those it lists) and of its moving grains' walls.
RestartState SubScene::own_state() const {
  const RestartState& b = base_;
  RestartState r;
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

namespace {

/// The stepping of one call of advance_with_grain_sleep.
class SteadyStepper {
 public:
  SteadyStepper(Simulation& whole, const SteadyGrainSleep& rule, GrainSleepState& state, std::int64_t each_steps,
                const std::function<void(Simulation&, std::int64_t)>& each)
      : whole_(whole), rule_(rule), state_(state), each_steps_(each_steps), each_(each) {
    const Particles& p = whole.particles();
    for (Index i = 0; i < p.size(); ++i) free_ += p.fixed[i] ? 0 : 1;
    if (state_.quiet_looks.size() != p.size()) state_.quiet_looks.assign(p.size(), 0);
    if (!state_.frozen.empty() && state_.frozen.size() != p.size()) state_.frozen.clear();
  }

  void advance(std::int64_t steps) {
    const std::int64_t target = whole_.step_count() + steps;
    if (!state_.frozen.empty()) hold(state_.frozen);
    while (now() < target) {
      const std::int64_t n = std::min(rule_.look_steps, target - now());
      if (at_rest_) {
        whole_.sleep_steps(target - now());
        break;
      }
      if (sub_) {
        step(sub_->sim(), n);
        state_.moving_grain_steps += static_cast<double>(n) * static_cast<double>(sub_->moving_here().size());
        look_at_moving_grains();
      } else {
        step(whole_, n);
        state_.moving_grain_steps += static_cast<double>(n) * static_cast<double>(free_);
        look_at_whole();
      }
    }
    if (sub_) sub_->merge_into(whole_);
  }

 private:
  [[nodiscard]] std::int64_t now() const { return sub_ ? sub_->sim().step_count() : whole_.step_count(); }

  void step(Simulation& s, std::int64_t n) {
    if (each_steps_ <= 0 || !each_) return s.step(n);
    for (std::int64_t done = 0; done < n; done += each_steps_) {
      const std::int64_t chunk = std::min(each_steps_, n - done);
      s.step(chunk);
      each_(s, chunk);
    }
  }

  /// Counts grain i's quiet looks; true while it is loud (not quiet at one of the last quiet_looks).
  bool count(Index i, double kinetic) {
    std::int64_t& quiet = state_.quiet_looks[i];
    quiet = kinetic > rule_.grain_kinetic_energy_J ? 0 : quiet + 1;
    return quiet < rule_.quiet_looks;
  }

  [[nodiscard]] double max_moving() const { return rule_.max_moving_fraction * static_cast<double>(free_); }
  [[nodiscard]] static double count_of(const Mask& m) { return static_cast<double>(std::count(m.begin(), m.end(), 1)); }

  void look_at_whole() {
    const Particles& p = whole_.particles();
    std::vector<Index> loud;
    for (Index i = 0; i < p.size(); ++i)
      if (!p.fixed[i] && count(i, kinetic_J(p, i))) loud.push_back(i);
    spdlog::trace("grain quiescence: look at step {}: {} of {} grains loud", whole_.step_count(), loud.size(), free_);
    if (static_cast<double>(loud.size()) > max_moving()) return;
    move_only(with_rings(p, loud, rule_.rings, whole_.config().skin_m, Mask(p.size(), 0)));
  }

  /// The moving set follows its loud grains: it grows where one reaches a held grain, and is made
  /// afresh around the loud ones once they and their rings are less than half of it (a pour's
  /// landed grains fall quiet behind its front).
  void look_at_moving_grains() {
    const Simulation& s = sub_->sim();
    const Particles& p = s.particles();
    std::vector<Index> loud, loud_here, loud_rim;
    for (const Index k : sub_->moving_here()) {
      const Index i = sub_->whole_of()[k];
      const double e = kinetic_J(p, k);
      if (count(i, e)) {
        loud.push_back(i);
        loud_here.push_back(k);
      }
      if (e > rule_.grain_kinetic_energy_J && sub_->touches_frozen(k)) loud_rim.push_back(i);
    }
    if (!loud_rim.empty()) {
      const Mask before = sub_->moving_mask();
      merge();
      return move_only(with_rings(whole_.particles(), loud_rim, rule_.rings, whole_.config().skin_m, before));
    }
    // the rings of the loud grains within this scene (its held grains are fixed here: not counted)
    const Mask near_loud = with_rings(p, loud_here, rule_.rings, s.config().skin_m, Mask(p.size(), 0));
    if (loud.empty() || 2.0 * count_of(near_loud) < static_cast<double>(sub_->moving_here().size()) ||
        sub_->strayed()) {
      merge();
      move_only(with_rings(whole_.particles(), loud, rule_.rings, whole_.config().skin_m,
                           Mask(whole_.particles().size(), 0)));
    }
  }

  /// Holds every grain but `moving`, unless it is too many to pay (the whole scene is integrated).
  void move_only(const Mask& moving) {
    if (count_of(moving) <= max_moving()) freeze_all_but(moving);
  }

  void freeze_all_but(const Mask& moving) {
    const Particles& p = whole_.particles();
    Mask frozen(p.size(), 0);
    for (Index i = 0; i < p.size(); ++i) frozen[i] = !p.fixed[i] && !moving[i];
    hold(frozen);
  }
  void hold(const Mask& frozen) {
    state_.frozen = frozen;
    at_rest_ = count_of(frozen) == static_cast<double>(free_);
    if (at_rest_) {
      spdlog::debug("grain quiescence: every grain at rest at step {}", whole_.step_count());
      return;
    }
    spdlog::debug("grain quiescence: {} grains move at step {}", free_ - static_cast<Index>(count_of(frozen)),
                  whole_.step_count());
    sub_ = std::make_unique<SubScene>(whole_, frozen, rule_.make_scene);
  }
  void merge() {
    sub_->merge_into(whole_);
    sub_.reset();
    state_.frozen.clear();
  }

  Simulation& whole_;
  const SteadyGrainSleep& rule_;
  GrainSleepState& state_;
  std::int64_t each_steps_;
  const std::function<void(Simulation&, std::int64_t)>& each_;
  Index free_ = 0;
  bool at_rest_ = false;
  std::unique_ptr<SubScene> sub_;
};

}  // namespace

void advance_with_grain_sleep(Simulation& whole, std::int64_t steps, const SteadyGrainSleep& rule,
                              GrainSleepState& state, std::int64_t each_steps,
                              const std::function<void(Simulation&, std::int64_t)>& each) {
  SteadyStepper(whole, rule, state, each_steps, each).advance(steps);
}

}  // namespace tidepile::dem
