#pragma once
#include <cmath>
#include <cstdint>

namespace tidepile::dem {

/// Chooses the team for each chunk of steps (issue 30): on cores of its own a team of N threads
/// is faster than one, but where the cores are shared (a laptop, a loaded node, two stages on two
/// cores) a thread that waits for a descheduled team mate spins through its time slice, and N
/// threads ran 4 to 21 times slower than one. The results do not depend on the team
/// (bit-identical for any thread count), so the governor may switch at any step.
///
/// Three measures of each chunk decide:
/// - a team chunk's availability, the CPU time its threads got over wall time x team: a team that
///   spins at its barriers uses its whole cores, so below `shared_below` a thread was off its
///   core, and the team gives way to one thread at once;
/// - while on one thread, how many of the processors it may use stood idle: the team comes back
///   when the others are free (no trial of the team, which on cores shared with a CPU hog runs a
///   step 60 times slower than one thread);
/// - wall time per step, for free cores where one thread is faster anyway (a small scene): the
///   team's cost from its own chunks against one thread's, timed now and then in a short probe.
/// Where the idle processors cannot be told (no /proc/stat), short probes of the team stand in.
/// Probes back off while the choice stands.
class ThreadGovernor {
 public:
  /// `spinning_waits`: the team's threads spin when they wait (OpenMP's default). With passive
  /// waits (OMP_WAIT_POLICY=passive) waiting costs no CPU, availability says nothing and only the
  /// wall times decide.
  explicit ThreadGovernor(int full_team, bool spinning_waits = true)
      : full_team_(full_team), spinning_waits_(spinning_waits) {}
  /// The team and the number of steps (at most `remaining`) to run next.
  struct Chunk {
    int team = 1;
    std::int64_t steps = 0;
    /// steps to run first and leave out of the measures: a team woken from sleep starts slowly,
    /// and in a short probe that start would read as a team off its cores
    std::int64_t untimed_steps = 0;
  };
  [[nodiscard]] Chunk next(std::int64_t remaining) const;
  /// What the chunk `next` gave took: wall seconds, its team's CPU seconds, and how many of the
  /// processors the process may use stood idle meanwhile on average (NaN: not known).
  void record(const Chunk& chunk, double wall_s, double cpu_s, double idle_cpus = NAN);
  [[nodiscard]] int chosen_team() const { return chosen_; }

  /// Below this share of its cores a team had a thread off its core (a spinning team uses ~1).
  static constexpr double shared_below = 0.85;
  /// The team comes back when this share of the processors it needs beyond one stood idle.
  static constexpr double free_above = 0.8;

 private:
  static constexpr double chunk_target_s = 0.02;  ///< long enough to time, short enough to adapt
  static constexpr int first_probe_after = 4;     ///< chunks of the chosen team before a probe
  static constexpr int max_probe_interval = 256;  ///< chunks between probes at the most
  void choose(int team);
  void back_off();
  void record_team(double per_step, bool shared);
  void record_one(double idle_cpus);
  [[nodiscard]] bool probes_team() const;
  int full_team_;
  bool spinning_waits_;
  int chosen_ = full_team_;
  bool team_slower_ = false;    ///< one thread was chosen because the team was slower on free cores
  double one_s_per_step_ = 0;   ///< one thread's cost (its chunks and probes); 0 = not measured
  double team_s_per_step_ = 0;  ///< the full team's, from its own chunks on cores it had to itself
  double idle_cpus_ = NAN;      ///< recent mean of idle processors while on one thread
  double steps_per_chunk_ = 16;
  int chunks_since_probe_ = 0;
  int probe_interval_ = first_probe_after;
};

}  // namespace tidepile::dem
