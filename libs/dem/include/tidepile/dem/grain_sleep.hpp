#pragma once
// Grain quiescence (issue 31): when the motion of a scene sits in a few grains, those and rings of
// their neighbours are integrated in a scene of their own (a SubScene) while every other grain is
// held still, its contacts keeping their springs. The local stage's quiescence (libs/local, where the
// forcing changes and wakes the pile) and the steady stepping below (a constant field: the local
// stage's quiet start) both step through it.
#include <cstdint>
#include <functional>
#include <memory>
#include <unordered_map>
#include <vector>

#include "tidepile/dem/simulation.hpp"

namespace tidepile::dem {

using Mask = std::vector<std::uint8_t>;  ///< one flag per particle of a scene
/// Makes a scene of the caller's walls, materials and force terms over these particles.
using SceneFactory = std::function<std::unique_ptr<Simulation>(Particles)>;

/// ½ m v² + ½ I ω² of particle i.
double kinetic_J(const Particles& p, std::size_t i);
/// The spins of a scene that none of its contacts acts on or feels, per particle (zero for fixed
/// ones). A contact without friction (the normal spring–dashpot alone) neither exerts a torque nor
/// reads a spin; one with sliding or rolling friction but no twisting friction (μ_t = 0, the
/// paper's materials) acts on and reads only the spin across its normal. So a grain whose contacts
/// are all frictionless keeps its whole spin, one with a single frictional contact its spin along
/// that normal, and one with more none: while its contacts stay so, that spin is constant in the
/// exact run and changes nothing else (docs/local.md, "Free spins").
std::vector<Vec3> free_spins(const Simulation& scene);
/// ½ m v² + ½ I |ω − ω_free|² of particle i: its motion but a free spin `free_spin`.
double felt_kinetic_J(const Particles& p, std::size_t i, const Vec3& free_spin);
/// How many of the particles are free grains (not fixed).
std::size_t free_grain_count(const Particles& p);
/// Whether particles i and j are within r_i + r_j + gap of each other.
bool within_reach(const Particles& p, std::size_t i, std::size_t j, double gap_m);
/// The particles outside `member` (free grains only, or any) within touching reach (r_i + r_j +
/// gap) of one of `of`, ascending. Plain distances: the scenes are not periodic.
std::vector<std::size_t> reached_from(const Particles& p, const std::vector<std::size_t>& of, const Mask& member,
                                      bool free_only, double gap_m);
/// `seeds` with `rings` rings of their free neighbours (within the skin), added to `in`.
Mask with_rings(const Particles& p, const std::vector<std::size_t>& seeds, int rings, double gap_m, Mask in);
std::vector<std::size_t> indices_of(const Mask& m);

/// The moving grains of a whole scene, and every particle they can touch held fixed (frozen grains
/// as if infinitely heavy, like the floor). Made from the whole scene's state, in which the frozen
/// grains are first brought to rest (their kinetic energy, below the grain level, booked as
/// dissipated), and merged back into it. `kept_spin` (per particle, when not empty): the spin a frozen
/// grain keeps (its free spin, free_spins), its motion but that being booked.
class SubScene {
 public:
  SubScene(const Simulation& whole, const Mask& frozen, const SceneFactory& make_scene,
           const std::vector<Vec3>& kept_spin = {});

  /// This scene's indices of its moving grains, ascending.
  [[nodiscard]] const std::vector<std::size_t>& moving_here() const { return moving_here_; }
  /// Whether moving grain k (this scene's index) touches a frozen grain now.
  [[nodiscard]] bool touches_frozen(std::size_t k) const;
  /// Whether a moving grain has moved so far that it could reach a particle this scene lacks.
  [[nodiscard]] bool strayed() const;

  [[nodiscard]] Simulation& sim() const { return *sim_; }
  /// The whole scene's index of each of this scene's particles.
  [[nodiscard]] const std::vector<std::size_t>& whole_of() const { return whole_of_; }
  [[nodiscard]] const Mask& moving_mask() const { return moving_; }

  /// The whole scene takes this scene's grains, their springs and ledgers; its forces are
  /// evaluated afresh (a frozen grain's changed with its moving neighbours).
  void merge_into(Simulation& whole) const;

 private:
  void bring_to_rest(const Particles& p, std::size_t i, const Vec3& kept_spin);
  const std::unordered_map<std::int64_t, std::size_t>& index_of_id() const;
  [[nodiscard]] RestartState own_state() const;

  RestartState base_;
  Mask moving_;                                         ///< per whole-scene particle
  std::vector<std::size_t> whole_of_;                   ///< this scene's particle k is the whole scene's whole_of_[k]
  std::vector<std::size_t> moving_here_, frozen_here_;  ///< this scene's indices of its moving and held frozen grains
  std::vector<Vec3> start_m_;                           ///< the moving grains' positions when this scene was made
  double margin_m_ = 0;
  std::unique_ptr<Simulation> sim_;
  mutable std::unordered_map<std::int64_t, std::size_t> index_;
};

/// Grain quiescence in a constant field: nothing but the grains' own motion wakes a held grain.
struct SteadyGrainSleep {
  double grain_kinetic_energy_J = 0;  ///< a grain above it is loud
  int quiet_looks = 3;                ///< looks in a row at most that quiet before a grain is held
  std::int64_t look_steps = 1024;     ///< steps between two looks at the grains
  int rings = 2;                      ///< rings of neighbours integrated with the loud grains
  double max_moving_fraction = 0.25;  ///< a larger moving set is integrated in the whole scene
  SceneFactory make_scene;
};

/// Where steady grain quiescence stands between two calls.
struct GrainSleepState {
  std::vector<std::int64_t> quiet_looks;  ///< per particle: looks in a row at which it was quiet
  Mask frozen;                            ///< per particle: 1 while held (empty: none is)
  double moving_grain_steps = 0;          ///< Σ over integrated steps of the grains integrated in it
};

/// Advances `whole` by `steps` under `rule`: while the loud grains with their rings are at most
/// max_moving_fraction of the free grains, only they are integrated, the rest held; a scene in
/// which no grain is loud stands still (Simulation::sleep_steps). `each` is called with the scene
/// stepped after every `each_steps` of its steps (0: never), e.g. to damp it. At return `whole`
/// holds every grain again; `state.frozen` says which the next call starts held.
void advance_with_grain_sleep(Simulation& whole, std::int64_t steps, const SteadyGrainSleep& rule,
                              GrainSleepState& state, std::int64_t each_steps = 0,
                              const std::function<void(Simulation&, std::int64_t)>& each = {});

}  // namespace tidepile::dem
