#pragma once
// Dormand–Prince 8(5,3) ("DOP853") embedded Runge–Kutta pair with step-size control and
// 7th-order dense output (Hairer, Nørsett & Wanner, Solving ODEs I, 2nd ed., §II.10; the
// coefficients are those of Hairer's dop853.f).
#include <functional>

#include "tidepile/core/vec.hpp"

namespace tidepile::body {

using OdeRhs = std::function<VecX(double t, const VecX& y)>;
/// Per-component error scale for a step from y_old to y_new: the local error of component i is
/// accepted when below scale_i (a mixed absolute/relative tolerance, usually rtol·|y_i|-like).
using ErrorScale = std::function<VecX(const VecX& y_old, const VecX& y_new)>;

/// The step just accepted, able to evaluate the 7th-order continuous extension in [t_old, t_new].
class DenseStep {
 public:
  double t_old = 0, t_new = 0;
  VecX y_old, y_new;
  [[nodiscard]] VecX at(double t) const;
  Eigen::Matrix<double, Eigen::Dynamic, 7> coefficients;  ///< F₀..F₆ of the interpolant (columns)
};

struct Dop853Options {
  ErrorScale scale;
  double initial_step_s = 0;  ///< 0: Hairer's starting-step heuristic
  double max_step_s = 0;      ///< 0: unbounded
  long long max_steps = 1000000;
  bool dense = true;  ///< compute the continuous extension (3 more stages per step)
  /// Applied to each accepted y_new before the next step (e.g. renormalising a quaternion).
  std::function<void(VecX& y)> project;
};

struct Dop853Stats {
  long long accepted = 0, rejected = 0, evaluations = 0;
  double error_sum = 0;  ///< Σ over accepted steps of the scaled local error norm (≤ 1 each)
};

using StepObserver = std::function<void(const DenseStep& step)>;

/// Integrates y' = f(t, y) from t0 to t1 (either direction); calls `observe` after every
/// accepted step. Returns y(t1). NumericalError on a non-finite state or when the step size
/// underflows or max_steps is exceeded.
VecX dop853_integrate(const OdeRhs& f, double t0, const VecX& y0, double t1, const Dop853Options& options,
                      const StepObserver& observe, Dop853Stats* stats = nullptr);

/// One step of the 8th-order solution with the given h (no control): for order tests.
struct Dop853Step {
  VecX y_new;
  DenseStep dense;
};
Dop853Step dop853_single_step(const OdeRhs& f, double t, const VecX& y, double h);

}  // namespace tidepile::body
