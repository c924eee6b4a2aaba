#include "quiescence.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <memory>
#include <unordered_map>
#include <vector>

#include "tidepile/dem/grain_sleep.hpp"

namespace tidepile::local::detail {

namespace {

using Index = std::size_t;
using Mask = dem::Mask;
/// Steps between two applications of the settle's damping after a wake (γ dt per application ≪ 1).
constexpr std::int64_t settle_damping_every_steps = 16;

using dem::indices_of;
using dem::SubScene;
using dem::with_rings;

/// The stepping of one call of advance_quiescent.
class Stepper {
 public:
  Stepper(dem::Simulation& whole, const Quiescence& q, SleepState& sleep, const frames::ForcingClock& clock,
          const frames::SiteInterpolant& forcing)
      : whole_(whole), q_(q), sleep_(sleep), clock_(clock), forcing_(forcing) {
    const dem::Particles& p = whole.particles();
    free_ = dem::free_grain_count(p);
    grain_level_J_ = q.grain_kinetic_energy_J > 0
                         ? q.grain_kinetic_energy_J
                         : q.kinetic_energy_J / static_cast<double>(std::max<std::size_t>(free_, 1));
    if (sleep_.grain_quiet_looks.size() != p.size()) sleep_.grain_quiet_looks.assign(p.size(), 0);
  }

  void advance_to(std::int64_t target) {
    if (!sleep_.frozen.empty()) sub_ = sub_scene(sleep_.frozen);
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
    const std::vector<Vec3> kept = kept_spins(whole_);  // the look's contacts: those at its start
    for (std::int64_t done = 0; done < n; done += settle_damping_every_steps) {
      const std::int64_t chunk = std::min(settle_damping_every_steps, n - done);
      whole_.step(chunk);
      whole_.damp_motion(std::exp(-q_.wake_damping_1_s * whole_.config().dt_s * static_cast<double>(chunk)), settling_,
                         kept);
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

  /// The spins a nap, a freeze or a settle leaves as they are, and the looks leave out: the free
  /// ones with keep_free_spins, else none.
  [[nodiscard]] std::vector<Vec3> kept_spins(const dem::Simulation& scene) const {
    return q_.keep_free_spins ? dem::free_spins(scene) : std::vector<Vec3>{};
  }
  /// Grain i's kinetic energy but its kept spin (`kept` empty: all of it).
  static double felt_kinetic_J(const dem::Particles& p, Index i, const std::vector<Vec3>& kept) {
    return dem::felt_kinetic_J(p, i, kept.empty() ? Vec3::Zero() : kept[i]);
  }
  [[nodiscard]] std::unique_ptr<SubScene> sub_scene(const Mask& frozen) const {
    return std::make_unique<SubScene>(whole_, frozen, q_.make_scene, kept_spins(whole_));
  }

  [[nodiscard]] std::int64_t now() const { return sub_ ? sub_->sim().step_count() : whole_.step_count(); }
  [[nodiscard]] double forcing_time() const {
    return clock_.forcing_time(static_cast<double>(now()) * whole_.config().dt_s);
  }
  /// Whether the effective gravity at forcing time tf differs from its value when the pile fell
  /// asleep, or grains were frozen, by more than `change` of that value's magnitude.
  [[nodiscard]] bool forcing_moved(double tf, double change) const {
    const Vec3 then = forcing_.at(sleep_.asleep_since_forcing_time_s).effective;
    return (forcing_.at(tf).effective - then).norm() > change * then.norm();
  }
  [[nodiscard]] double nap_change() const { return q_.nap_wake_change > 0 ? q_.nap_wake_change : q_.wake_change; }

  /// Skips steps, looking at the forcing every wake_probe_s, up to the first that wakes the pile or
  /// `target`.
  void doze(std::int64_t target) {
    const double dt = whole_.config().dt_s;
    const std::int64_t from = now();
    const std::int64_t probe = std::max<std::int64_t>(1, std::llround(q_.wake_probe_s / dt));
    std::int64_t wake = from + probe;
    while (wake < target && !forcing_moved(clock_.forcing_time(static_cast<double>(wake) * dt), nap_change()))
      wake += probe;
    wake = std::min(wake, target);
    whole_.sleep_steps(wake - from, kept_spins(whole_));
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
    const std::vector<Vec3> free = kept_spins(whole_);
    double kinetic = 0;
    std::vector<Index> loud;
    for (Index i = 0; i < p.size(); ++i) {
      if (p.fixed[i]) continue;
      const double k = felt_kinetic_J(p, i, free);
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
    if (forcing_moved(forcing_time(), q_.wake_change)) return thaw();
    const dem::Particles& p = sub_->sim().particles();
    const std::vector<Vec3> free = kept_spins(sub_->sim());
    double kinetic = 0;
    std::vector<Index> loud_rim;  // loud grains that touch a frozen one
    for (const Index k : sub_->moving_here()) {
      const Index i = sub_->whole_of()[k];
      const double e = felt_kinetic_J(p, k, free);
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
    sub_ = sub_scene(frozen);
  }

  [[nodiscard]] double max_moving() const { return q_.max_moving_fraction * static_cast<double>(free_); }

  void freeze_all_but(const Mask& moving) {
    const dem::Particles& p = whole_.particles();
    spdlog::debug("grain quiescence: {} grains move at step {}", std::count(moving.begin(), moving.end(), 1), now());
    sleep_.frozen.assign(p.size(), 0);
    for (Index i = 0; i < p.size(); ++i) sleep_.frozen[i] = !p.fixed[i] && !moving[i];
    sub_ = sub_scene(sleep_.frozen);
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
  if (q.kinetic_energy_J <= 0) {  // every grain integrated: /summary/integrated_grain_fraction is 1
    const auto free = static_cast<double>(dem::free_grain_count(sim.particles()));
    sleep.moving_grain_steps += static_cast<double>(target - sim.step_count()) * free;
    return sim.step(target - sim.step_count());
  }
  Stepper(sim, q, sleep, clock, forcing).advance_to(target);
}

}  // namespace tidepile::local::detail
