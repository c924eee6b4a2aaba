// DOP853: the transcribed tableau gives 8th-order steps and a 7th-order continuous extension.
#include <gtest/gtest.h>

#include <cmath>

#include "tidepile/body/dop853.hpp"

namespace {
using namespace tidepile;
using namespace tidepile::body;

// y' = −y²·t (nonautonomous, nonlinear): y(t) = 2/(2/y0 + t²)... with y0 = 1: y = 2/(2 + t²).
VecX rhs(double t, const VecX& y) {
  VecX d(1);
  d(0) = -y(0) * y(0) * t;
  return d;
}
double exact(double t) { return 2.0 / (2.0 + t * t); }

TEST(Dop853, StepAndDenseOutputConvergeAtTheirOrders) {
  // One step from t0 = 0.5: local error O(h⁹) of the 8th-order solution, O(h⁸) of the dense
  // output (order 7) at an asymmetric point x = 0.3 of the step.
  const double t0 = 0.5;
  VecX y0(1);
  y0(0) = exact(t0);
  double prev_step = 0, prev_dense = 0;
  for (double h : {0.4, 0.2, 0.1}) {
    const Dop853Step s = dop853_single_step(rhs, t0, y0, h);
    const double step_error = std::abs(s.y_new(0) - exact(t0 + h));
    const double dense_error = std::abs(s.dense.at(t0 + 0.3 * h)(0) - exact(t0 + 0.3 * h));
    if (prev_step > 0) {
      EXPECT_GT(std::log2(prev_step / step_error), 8.5) << "h = " << h;
      EXPECT_GT(std::log2(prev_dense / dense_error), 7.5) << "h = " << h;
    }
    EXPECT_DOUBLE_EQ(s.dense.at(t0 + h)(0), s.y_new(0));  // the extension ends on the step
    prev_step = step_error;
    prev_dense = dense_error;
  }
}

TEST(Dop853, ToleranceControlsTheGlobalError) {
  VecX y0(1);
  y0(0) = 1.0;
  double prev = 1;
  for (double rtol : {1e-6, 1e-9, 1e-12}) {
    Dop853Options opt;
    opt.scale = [rtol](const VecX&, const VecX&) { return VecX::Constant(1, rtol); };
    const VecX back = dop853_integrate(rhs, 0.0, y0, -5.0, opt, {});  // backward, too
    const double err = std::abs(back(0) - exact(-5.0));
    EXPECT_LT(err, 100 * rtol);
    EXPECT_LT(err, prev);
    prev = err;
  }
}

}  // namespace
