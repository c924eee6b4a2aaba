#pragma once
#include <cstdint>

namespace tidepile::dem {

/// Chooses the team for each chunk of steps from the wall time the chunks took (issue 30): on
/// cores of its own a team of N threads is faster than one, but where the cores are shared (a
/// laptop, a loaded node, two stages on two cores) a thread that waits for a descheduled team
/// mate loses a whole time slice, and N threads ran 4 to 21 times slower than one. The results do
/// not depend on the team (bit-identical for any thread count), so the governor may switch at any
/// step. It runs the full team, times a chunk of one thread now and then, and keeps whichever
/// costs less per step; the probes of the slower team back off while it stays slower, so they
/// cost a few per cent at most.
class ThreadGovernor {
 public:
  explicit ThreadGovernor(int full_team) : full_team_(full_team) {}
  /// The team and the number of steps (at most `remaining`) to run next.
  struct Chunk {
    int team = 1;
    std::int64_t steps = 0;
  };
  [[nodiscard]] Chunk next(std::int64_t remaining) const;
  /// What the chunk `next` gave took, in wall seconds.
  void record(const Chunk& chunk, double seconds);
  [[nodiscard]] int chosen_team() const { return chosen_; }

 private:
  static constexpr double chunk_target_s = 0.02;  ///< long enough to time, short enough to adapt
  static constexpr int first_probe_after = 4;     ///< chunks of the chosen team before a probe
  static constexpr int max_probe_interval = 256;  ///< chunks between probes at the most
  [[nodiscard]] int other() const { return chosen_ == 1 ? full_team_ : 1; }
  int full_team_;
  int chosen_ = full_team_;
  double cost_s_per_step_[2] = {0, 0};  ///< [0]: one thread, [1]: the full team; 0 = not measured
  double steps_per_chunk_ = 16;
  int chunks_since_probe_ = 0;
  int probe_interval_ = first_probe_after;
};

}  // namespace tidepile::dem
