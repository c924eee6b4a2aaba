#pragma once
#include <array>
#include <cstdint>

namespace tidepile {

/// xoshiro256** 1.0 (Blackman & Vigna 2018), seeded through SplitMix64.
/// Chosen because its output is fixed by its definition: the same seed gives the same
/// stream on every compiler and platform, unlike std:: distributions. Transforms to
/// other distributions are written by hand on top of uniform01().
class Rng {
 public:
  using State = std::array<std::uint64_t, 4>;
  explicit Rng(std::uint64_t seed) {
    for (auto& word : state_) word = splitmix64(seed);
  }
  /// The generator where state() was taken (an exact checkpoint continues the same stream).
  static Rng from_state(const State& state) {
    Rng rng(0);
    rng.state_ = state;
    return rng;
  }
  [[nodiscard]] State state() const { return state_; }
  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  State state_{};
};

}  // namespace tidepile
