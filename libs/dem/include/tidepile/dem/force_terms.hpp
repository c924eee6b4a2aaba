#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "tidepile/core/vec.hpp"

namespace tidepile::dem {

/// What an external force term may look at: positions and the velocities predicted to the force
/// evaluation time, so position- and velocity-dependent terms (centrifugal −ω×(ω×(l+r)),
/// Coriolis −2ω×v, tides, self-gravity) plug in here.
struct ForceContext {
  double time_s = 0;
  std::int64_t step = 0;  ///< the engine's step count at this evaluation (time_s = step dt)
  std::span<const Vec3> position_m;
  std::span<const Vec3> velocity_m_s;
  std::span<const double> mass_kg;
  std::span<const int> moving;  ///< indices of the particles that are not fixed, ascending: the only ones to fill
};

/// One external force term. The driver calls add_forces once per step for the whole particle set
/// (one virtual call per step, not per particle); a scene without terms skips the pass entirely.
class ForceTerm {
 public:
  virtual ~ForceTerm() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// Adds this term's force (N) on each moving particle (context.moving) to force_N; the entries of
  /// fixed particles are never read, so a term need not compute them.
  virtual void add_forces(const ForceContext& context, std::span<Vec3> force_N) const = 0;
  /// Whether the force on a grain depends on that grain alone (and the time). The engine then calls
  /// add_forces inside its parallel kick–drift pass, from each thread at once with the grains it
  /// has just drifted (a part of context.moving), instead of in a serial pass of its own.
  [[nodiscard]] virtual bool per_grain() const { return false; }
};

/// Uniform acceleration field g (m/s²): F = m g.
class UniformGravity final : public ForceTerm {
 public:
  explicit UniformGravity(const Vec3& acceleration_m_s2) : acceleration_m_s2_(acceleration_m_s2) {}
  [[nodiscard]] std::string name() const override { return "uniform_gravity"; }
  void add_forces(const ForceContext& context, std::span<Vec3> force_N) const override;
  [[nodiscard]] bool per_grain() const override { return true; }
  [[nodiscard]] const Vec3& acceleration_m_s2() const { return acceleration_m_s2_; }

 private:
  Vec3 acceleration_m_s2_;
};

/// Force terms by name (registry): "uniform_gravity" with the vector parameter. Throws InputError otherwise.
std::unique_ptr<ForceTerm> make_force_term(const std::string& name, const Vec3& vector_parameter);

}  // namespace tidepile::dem
