#include "tidepile/body/flyby.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "tidepile/core/error.hpp"

namespace tidepile::body {

FiducialGeometry fiducial_geometry(int number) {
  if (number < 1 || number > 12)
    throw InputError(InputProblem{"parameters", "trajectory", std::to_string(number), "a fiducial trajectory 1..12"});
  const Vec3 axis[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  // Orbit-plane normals of each set (SPEC §3, paper Fig. 8): set A (planet on x) in the planes
  // xy (normal z) then xz (normal y); set B (y) in xy then yz (normal x); set C (z) in xz then yz.
  // This makes {1,2,5,6} share the plane xy, {3,4,9,10} xz and {7,8,11,12} yz (paper §3.2).
  const int normals[3][2] = {{2, 1}, {2, 0}, {1, 0}};
  const int set = (number - 1) / 4, within = (number - 1) % 4;
  const double sense = within % 2 == 0 ? 1.0 : -1.0;  // odd: +axis (prograde in xy), even: −axis
  return {axis[set], sense * axis[normals[set][within / 2]]};
}

Quat perigee_attitude(const FiducialGeometry& g) {
  // BDY triad (p̂, ĥ×p̂, ĥ) maps onto SPC (−x, −y, +z): p̂ → −x (planet seen from the body),
  // ĥ → +z (orbit normal), and the planet's motion relative to the body, ĥ×p̂, → −y.
  const Vec3 p = g.planet_direction_body.normalized();
  const Vec3 h = g.orbit_normal_body.normalized();
  if (std::abs(p.dot(h)) > 1e-12)
    throw InputError(InputProblem{"parameters", "orbit normal", "not perpendicular to the planet direction",
                                  "perpendicular unit vectors"});
  Mat3 body_triad, spc_triad;
  body_triad << p, h.cross(p), h;
  spc_triad << -Vec3::UnitX(), -Vec3::UnitY(), Vec3::UnitZ();
  return Quat(Mat3(spc_triad * body_triad.transpose())).normalized();
}

ErrorScale rigid_state_scale(double rtol, const RigidState& reference) {
  const VecX ref = reference.to_vector();
  return [rtol, ref](const VecX& y_old, const VecX& y_new) {
    VecX scale(RigidState::size);
    const int start[4] = {0, 3, 6, 10}, length[4] = {3, 3, 4, 3};
    for (int b = 0; b < 4; ++b) {
      const double size =
          std::max({y_old.segment(start[b], length[b]).norm(), y_new.segment(start[b], length[b]).norm(),
                    ref.segment(start[b], length[b]).norm(), 1e-300});
      scale.segment(start[b], length[b]).setConstant(rtol * size);
    }
    return scale;
  };
}

RigidState integrate_rigid_body(const RigidBody& body, double t0, const RigidState& s0, double t1, double rtol,
                                const StepObserver& observe, Dop853Stats* stats, bool dense) {
  Dop853Options opt;
  opt.scale = rigid_state_scale(rtol, s0);
  opt.dense = dense;
  opt.project = [](VecX& y) { y.segment<4>(6).normalize(); };
  const OdeRhs rhs = [&body](double, const VecX& y) { return body.derivative(y); };
  return RigidState::from_vector(dop853_integrate(rhs, t0, s0.to_vector(), t1, opt, observe, stats));
}

SpinEpoch spin_epoch_from_name(const std::string& name) {
  if (name == "perigee") return SpinEpoch::perigee;
  if (name == "start") return SpinEpoch::start;
  throw InputError(InputProblem{"parameters", "spin_epoch", name, "perigee or start"});
}

std::string to_string(SpinEpoch epoch) { return epoch == SpinEpoch::perigee ? "perigee" : "start"; }

double automatic_cadence_s(double perigee_distance_m, double perigee_speed_m_s) {
  const double limit = perigee_distance_m / perigee_speed_m_s / 400.0;
  const double decade = std::pow(10.0, std::floor(std::log10(limit)));
  for (double mantissa : {5.0, 2.0, 1.0})
    if (mantissa * decade <= limit) return mantissa * decade;
  return decade;
}

namespace {

RigidState perigee_state(const FlybyConfig& c, const Vec3& omega_body) {
  RigidState s;
  s.position_m = Vec3(c.perigee_distance_m, 0, 0);
  s.velocity_m_s = Vec3(0, c.perigee_speed_m_s, 0);
  s.attitude = c.perigee_attitude.normalized();
  s.omega_rad_s = omega_body;
  return s;
}

/// Shooting for the spin epoch "start": the ω at perigee whose backward integration ends with
/// the requested ω at the start time. Newton's method, Jacobian by forward differences.
Vec3 shoot_perigee_omega(const RigidBody& body, const FlybyConfig& c, double t_start, double* residual) {
  const Vec3 target = c.spin_omega_body_rad_s;
  const double size = std::max(target.norm(), 1e-300);
  const auto miss = [&](const Vec3& w) {
    return Vec3(integrate_rigid_body(body, 0.0, perigee_state(c, w), t_start, c.rtol).omega_rad_s - target);
  };
  Vec3 w = target;
  Vec3 f = miss(w);
  for (int it = 0; it < 12 && f.norm() > std::max(10.0 * c.rtol, 1e-14) * size; ++it) {
    Mat3 J;
    const double delta = 1e-6 * size;
    for (int k = 0; k < 3; ++k) J.col(k) = (miss(w + delta * Vec3::Unit(k)) - f) / delta;
    w -= J.partialPivLu().solve(f);
    f = miss(w);
  }
  *residual = f.norm() / size;
  return w;
}

/// Sample times: k·cadence strictly inside (t_start, t_end), plus both ends.
std::vector<double> sample_times(double t_start, double t_end, double cadence) {
  std::vector<double> times{t_start};
  for (long long k = static_cast<long long>(std::floor(t_start / cadence)) + 1; k * cadence < t_end; ++k)
    if (k * cadence > t_start) times.push_back(static_cast<double>(k) * cadence);
  times.push_back(t_end);
  return times;
}

RigidState state_of(const VecX& y) { return RigidState::from_vector(y); }

/// Dense samples of one pass: the targets (in integration order) evaluated inside each step.
class PassSampler {
 public:
  explicit PassSampler(std::vector<double> targets) : targets_(std::move(targets)) {}
  void observe(const DenseStep& step) {
    const double lo = std::min(step.t_old, step.t_new), hi = std::max(step.t_old, step.t_new);
    while (next_ < targets_.size() && targets_[next_] >= lo && targets_[next_] <= hi) {
      states_.push_back(state_of(step.at(targets_[next_])));
      ++next_;
    }
  }
  /// A sample known without interpolation (the initial state of the pass).
  void exact(double t, const RigidState& s) {
    if (next_ < targets_.size() && targets_[next_] == t) {
      states_.push_back(s);
      ++next_;
    }
  }
  [[nodiscard]] const std::vector<RigidState>& states() const { return states_; }
  [[nodiscard]] bool complete() const { return next_ == targets_.size(); }

 private:
  std::vector<double> targets_;
  std::size_t next_ = 0;
  std::vector<RigidState> states_;
};

/// Targets of both passes (samples and mid-sample checkpoints), each in integration order.
struct PassTargets {
  std::vector<double> backward, forward;
};

PassTargets split_targets(const std::vector<double>& times) {
  PassTargets p;
  for (double t : times) (t < 0 ? p.backward : p.forward).push_back(t);
  std::sort(p.backward.rbegin(), p.backward.rend());
  std::sort(p.forward.begin(), p.forward.end());
  return p;
}

/// States at `times` (sorted ascending) from the two passes, in time order.
std::vector<RigidState> merge(const PassSampler& back, const PassSampler& fwd) {
  std::vector<RigidState> out;
  out.reserve(back.states().size() + fwd.states().size());
  // back's states are in descending time order.
  for (auto it = back.states().rbegin(); it != back.states().rend(); ++it) out.push_back(*it);
  for (const auto& s : fwd.states()) out.push_back(s);
  return out;
}

void fill_record(const RigidBody& body, const MatN3& markers, const std::vector<double>& times,
                 const std::vector<RigidState>& states, FlybyRecord& rec) {
  const auto n = static_cast<Eigen::Index>(times.size());
  rec.time_s.resize(n);
  rec.position_m.resize(n, 3);
  rec.velocity_m_s.resize(n, 3);
  rec.acceleration_m_s2.resize(n, 3);
  rec.quaternion.resize(n, 4);
  rec.omega_rad_s.resize(n, 3);
  rec.omega_dot_rad_s2.resize(n, 3);
  rec.planet_position_m = MatN3::Zero(n, 3);
  rec.marker_position_m.resize(n, 9);
  for (Eigen::Index i = 0; i < n; ++i) {
    const RigidState& s = states[static_cast<std::size_t>(i)];
    rec.time_s(i) = times[static_cast<std::size_t>(i)];
    rec.position_m.row(i) = s.position_m.transpose();
    rec.velocity_m_s.row(i) = s.velocity_m_s.transpose();
    const Loads loads = body.loads(s.position_m, s.attitude.toRotationMatrix());
    rec.acceleration_m_s2.row(i) = (loads.force_N / body.mass_kg()).transpose();
    rec.quaternion.row(i) << s.attitude.w(), s.attitude.x(), s.attitude.y(), s.attitude.z();
    rec.omega_rad_s.row(i) = s.omega_rad_s.transpose();
    rec.omega_dot_rad_s2.row(i) = body.angular_acceleration(s.omega_rad_s, loads.torque_body_N_m).transpose();
    for (int k = 0; k < 3; ++k)
      rec.marker_position_m.block<1, 3>(i, 3 * k) =
          (s.position_m + s.attitude * Vec3(markers.row(k).transpose())).transpose();
  }
}

/// Perigee of the record: the root of g = R·V (g' = V² + R·A) by bisection on the cubic Hermite
/// interpolant between the two samples that bracket it; distance from the Hermite of |R|².
void find_perigee(FlybyRecord& rec) {
  const auto g = [&](Eigen::Index i) { return rec.position_m.row(i).dot(rec.velocity_m_s.row(i)); };
  const auto dg = [&](Eigen::Index i) {
    return rec.velocity_m_s.row(i).squaredNorm() + rec.position_m.row(i).dot(rec.acceleration_m_s2.row(i));
  };
  const auto hermite = [](double t0, double t1, double y0, double y1, double d0, double d1, double t) {
    const double h = t1 - t0, x = (t - t0) / h;
    const double h00 = (1 + 2 * x) * (1 - x) * (1 - x), h10 = x * (1 - x) * (1 - x), h01 = x * x * (3 - 2 * x),
                 h11 = x * x * (x - 1);
    return h00 * y0 + h10 * h * d0 + h01 * y1 + h11 * h * d1;
  };
  for (Eigen::Index i = 0; i + 1 < rec.time_s.size(); ++i) {
    if (!(g(i) <= 0 && g(i + 1) > 0)) continue;
    const double t0 = rec.time_s(i), t1 = rec.time_s(i + 1);
    double lo = t0, hi = t1;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      (hermite(t0, t1, g(i), g(i + 1), dg(i), dg(i + 1), mid) <= 0 ? lo : hi) = mid;
    }
    rec.perigee_time_s = 0.5 * (lo + hi);
    const double r2 = hermite(t0, t1, rec.position_m.row(i).squaredNorm(), rec.position_m.row(i + 1).squaredNorm(),
                              2 * g(i), 2 * g(i + 1), rec.perigee_time_s);
    rec.perigee_distance_m = std::sqrt(r2);
    const double v2 =
        hermite(t0, t1, rec.velocity_m_s.row(i).squaredNorm(), rec.velocity_m_s.row(i + 1).squaredNorm(),
                2 * rec.velocity_m_s.row(i).dot(rec.acceleration_m_s2.row(i)),
                2 * rec.velocity_m_s.row(i + 1).dot(rec.acceleration_m_s2.row(i + 1)), rec.perigee_time_s);
    rec.perigee_speed_m_s = std::sqrt(v2);
    return;
  }
  throw NumericalError("flyby: the record holds no perigee (R·V never changes sign from - to +)");
}

/// Errors against the analytic orbit and the invariants, over the record.
void orbit_and_invariant_errors(const RigidBody& body, const KeplerOrbit& orbit, const std::vector<RigidState>& states,
                                const VecX& times, const RigidState& at_perigee, FlybyErrors& e) {
  const double E0 = body.energy_J(at_perigee);
  const Vec3 L0 = body.angular_momentum(at_perigee);
  for (std::size_t i = 0; i < states.size(); ++i) {
    const KeplerState k = orbit.state_at(times(static_cast<Eigen::Index>(i)));
    const RigidState& s = states[i];
    e.orbit_position_error_relative =
        std::max(e.orbit_position_error_relative, (s.position_m - k.position_m).norm() / k.position_m.norm());
    e.orbit_velocity_error_relative =
        std::max(e.orbit_velocity_error_relative, (s.velocity_m_s - k.velocity_m_s).norm() / k.velocity_m_s.norm());
    e.energy_drift_relative = std::max(e.energy_drift_relative, std::abs(body.energy_J(s) - E0) / std::abs(E0));
    e.angular_momentum_drift_relative =
        std::max(e.angular_momentum_drift_relative, (body.angular_momentum(s) - L0).norm() / L0.norm());
  }
}

/// Cubic (4-point Lagrange) interpolation of the record at the checkpoints (mid-samples), compared
/// with the integrator's dense output there: what a reader interpolating the record loses.
void interpolation_errors(const FlybyRecord& rec, const std::vector<double>& checks,
                          const std::vector<RigidState>& truth, FlybyErrors& e) {
  const Eigen::Index n = rec.time_s.size();
  // four points, or all of a record shorter than that (read past its end before: found by ASan)
  const int points = static_cast<int>(std::min<Eigen::Index>(4, n));
  if (points < 2) return;
  for (std::size_t k = 0; k < checks.size(); ++k) {
    const double t = checks[k];
    const Eigen::Index upper = std::upper_bound(rec.time_s.data(), rec.time_s.data() + n, t) - rec.time_s.data();
    const Eigen::Index first = std::clamp<Eigen::Index>(upper - points / 2, 0, n - points);
    double w[4];
    for (int j = 0; j < points; ++j) {
      w[j] = 1;
      for (int m = 0; m < points; ++m)
        if (m != j) w[j] *= (t - rec.time_s(first + m)) / (rec.time_s(first + j) - rec.time_s(first + m));
    }
    Vec3 r = Vec3::Zero(), omega = Vec3::Zero();
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    for (int j = 0; j < points; ++j) {
      r += w[j] * rec.position_m.row(first + j).transpose();
      omega += w[j] * rec.omega_rad_s.row(first + j).transpose();
      q += w[j] * rec.quaternion.row(first + j).transpose();
    }
    const RigidState& s = truth[k];
    e.interpolation_position_relative =
        std::max(e.interpolation_position_relative, (r - s.position_m).norm() / s.position_m.norm());
    e.interpolation_omega_relative = std::max(e.interpolation_omega_relative,
                                              (omega - s.omega_rad_s).norm() / std::max(s.omega_rad_s.norm(), 1e-300));
    e.interpolation_attitude_rad = std::max(e.interpolation_attitude_rad,
                                            attitude_angle_rad(Quat(q(0), q(1), q(2), q(3)).normalized(), s.attitude));
  }
}

void add_stats(Dop853Stats& total, const Dop853Stats& pass) {
  total.accepted += pass.accepted;
  total.rejected += pass.rejected;
  total.evaluations += pass.evaluations;
  total.error_sum += pass.error_sum;
}

}  // namespace

FlybyRecord run_flyby(const RigidBody& body, const MatN3& markers, const FlybyConfig& c,
                      const std::function<void(double)>& progress) {
  const KeplerOrbit orbit(body.gm(), c.perigee_distance_m, c.perigee_speed_m_s);
  FlybyRecord rec;
  rec.start_time_s = -orbit.time_to_distance_s(c.start_distance_m);
  rec.end_time_s = orbit.time_to_distance_s(c.end_distance_m);
  if (!(c.cadence_s > 0))
    throw InputError(InputProblem{"parameters", "cadence", fmt::format("{} s", c.cadence_s), "> 0"});

  rec.omega_perigee_rad_s = c.spin_omega_body_rad_s;
  if (c.spin_epoch == SpinEpoch::start)
    rec.omega_perigee_rad_s =
        shoot_perigee_omega(body, c, rec.start_time_s, &rec.errors.spin_shooting_residual_relative);
  const RigidState s0 = perigee_state(c, rec.omega_perigee_rad_s);

  const std::vector<double> times = sample_times(rec.start_time_s, rec.end_time_s, c.cadence_s);
  std::vector<double> checks;
  for (std::size_t i = 0; i + 1 < times.size(); ++i) checks.push_back(0.5 * (times[i] + times[i + 1]));
  const PassTargets sample_targets = split_targets(times), check_targets = split_targets(checks);

  PassSampler back(sample_targets.backward), fwd(sample_targets.forward);
  PassSampler back_check(check_targets.backward), fwd_check(check_targets.forward);
  Dop853Stats pass_stats;
  integrate_rigid_body(
      body, 0.0, s0, rec.start_time_s, c.rtol,
      [&](const DenseStep& step) {
        back.observe(step);
        back_check.observe(step);
        if (progress) progress(-step.t_new);
      },
      &pass_stats, true);
  add_stats(rec.stats, pass_stats);
  // The forward pass starts from the imposed perigee state itself (t = 0 is its first sample).
  fwd.exact(0.0, s0);
  integrate_rigid_body(
      body, 0.0, s0, rec.end_time_s, c.rtol,
      [&](const DenseStep& step) {
        fwd.observe(step);
        fwd_check.observe(step);
        if (progress) progress(-rec.start_time_s + step.t_new);
      },
      &pass_stats, true);
  add_stats(rec.stats, pass_stats);
  if (!back.complete() || !fwd.complete() || !back_check.complete() || !fwd_check.complete())
    throw NumericalError("flyby: the dense output did not cover every sample time");

  const std::vector<RigidState> states = merge(back, fwd);
  fill_record(body, markers, times, states, rec);
  find_perigee(rec);
  rec.errors.integration_error_estimate = c.rtol * rec.stats.error_sum;
  orbit_and_invariant_errors(body, orbit, states, rec.time_s, s0, rec.errors);
  const std::vector<RigidState> check_states = merge(back_check, fwd_check);
  interpolation_errors(rec, checks, check_states, rec.errors);
  return rec;
}

}  // namespace tidepile::body
