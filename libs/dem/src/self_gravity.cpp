#include "tidepile/dem/self_gravity.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>

#include "tidepile/core/error.hpp"

namespace tidepile::dem {

namespace {

/// Positions, masses and radii as plain arrays (one gather per evaluation).
struct Sources {
  std::vector<double> x, y, z, m, s;
  Sources(std::span<const Vec3> position, std::span<const double> mass, std::span<const double> radius) {
    const std::size_t n = position.size();
    x.resize(n), y.resize(n), z.resize(n), m.assign(mass.begin(), mass.end()), s.assign(radius.begin(), radius.end());
    for (std::size_t j = 0; j < n; ++j) x[j] = position[j].x(), y[j] = position[j].y(), z[j] = position[j].z();
  }
};

/// 1/max(r, R)³: 1/r³ outside contact, 1/R³ inside (the field of a uniform sphere of radius R = s_i + s_j, Gauss's
/// law).
inline double kernel(double r2, double contact_m) {
  const double q = std::max(std::sqrt(r2), contact_m);
  return 1.0 / (q * q * q);
}

/// Σ_j m_j (x_j − x_i) k(r_ij) over j in [begin, end), in index order (the self term is exactly zero).
inline void sum_range(const Sources& src, std::size_t i, std::size_t begin, std::size_t end, const int* order,
                      double& ax, double& ay, double& az) {
  const double xi = src.x[i], yi = src.y[i], zi = src.z[i], si = src.s[i];
  for (std::size_t k = begin; k < end; ++k) {
    const auto j = order ? static_cast<std::size_t>(order[k]) : k;
    const double dx = src.x[j] - xi, dy = src.y[j] - yi, dz = src.z[j] - zi;
    const double w = src.m[j] * kernel(dx * dx + dy * dy + dz * dz, si + src.s[j]);
    ax += w * dx, ay += w * dy, az += w * dz;
  }
}

/// Direct sum over all partners in four lanes (lane l takes j ≡ l mod 4, in index order; the lanes
/// are added as (l0 + l1) + (l2 + l3), then the tail): a fixed order, and one the compiler vectorises.
Vec3 direct_acceleration(const Sources& src, std::size_t i, double g) {
  constexpr std::size_t lanes = 4;
  const double xi = src.x[i], yi = src.y[i], zi = src.z[i], si = src.s[i];
  const std::size_t n = src.x.size(), body = n - n % lanes;
  double ax[lanes] = {}, ay[lanes] = {}, az[lanes] = {};
  for (std::size_t j = 0; j < body; j += lanes) {
    for (std::size_t l = 0; l < lanes; ++l) {
      const double dx = src.x[j + l] - xi, dy = src.y[j + l] - yi, dz = src.z[j + l] - zi;
      const double q = std::max(std::sqrt(dx * dx + dy * dy + dz * dz), si + src.s[j + l]);
      const double w = src.m[j + l] / (q * q * q);  // the kernel above, inlined for vectorisation
      ax[l] += w * dx, ay[l] += w * dy, az[l] += w * dz;
    }
  }
  double tx = (ax[0] + ax[1]) + (ax[2] + ax[3]), ty = (ay[0] + ay[1]) + (ay[2] + ay[3]);
  double tz = (az[0] + az[1]) + (az[2] + az[3]);
  sum_range(src, i, body, n, nullptr, tx, ty, tz);
  return g * Vec3(tx, ty, tz);
}

/// Barnes–Hut octree over all particles, built serially (deterministic): a node's particles keep
/// index order within each octant; children are visited in octant order.
class Octree {
 public:
  Octree(const Sources& src, int leaf_size) : src_(src), leaf_size_(std::max(1, leaf_size)) {
    const std::size_t n = src.x.size();
    order_.resize(n);
    for (std::size_t j = 0; j < n; ++j) order_[j] = static_cast<int>(j);
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (std::size_t j = 0; j < n; ++j) {
      const Vec3 p(src.x[j], src.y[j], src.z[j]);
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    if (n == 0) return;
    build(0.5 * (lo + hi), 0.5 * (hi - lo).maxCoeff() * (1 + 1e-12) + 1e-300, 0, n, 0);
  }

  Vec3 acceleration(std::size_t i, double theta, double g) const {
    double ax = 0, ay = 0, az = 0;
    std::array<int, 512> stack{};
    int top = 0;
    if (!nodes_.empty()) stack[top++] = 0;
    const Vec3 xi(src_.x[i], src_.y[i], src_.z[i]);
    while (top > 0) {
      const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
      const Vec3 d = node.com - xi;
      const bool inside = ((xi - node.centre).cwiseAbs().array() <= node.half).all();
      // Barnes (1994) criterion: accept when l/θ + δ < d, δ = |centre of mass − cell centre|.
      if (!inside && 2 * node.half / theta + node.offset < d.norm()) {
        const double w = node.mass * kernel(d.squaredNorm(), src_.s[i] + node.max_radius);
        ax += w * d.x(), ay += w * d.y(), az += w * d.z();
      } else if (node.leaf) {
        sum_range(src_, i, node.begin, node.end, order_.data(), ax, ay, az);
      } else {
        for (int c = 7; c >= 0; --c)
          if (node.child[static_cast<std::size_t>(c)] >= 0) stack[top++] = node.child[static_cast<std::size_t>(c)];
      }
    }
    return g * Vec3(ax, ay, az);
  }

 private:
  struct Node {
    Vec3 centre = Vec3::Zero(), com = Vec3::Zero();
    double half = 0, mass = 0, max_radius = 0, offset = 0;
    std::size_t begin = 0, end = 0;
    std::array<int, 8> child{-1, -1, -1, -1, -1, -1, -1, -1};
    bool leaf = true;
  };

  int build(const Vec3& centre, double half, std::size_t begin, std::size_t end, int depth) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.push_back({});
    Node node;
    node.centre = centre, node.half = half, node.begin = begin, node.end = end;
    Vec3 moment = Vec3::Zero();
    for (std::size_t k = begin; k < end; ++k) {
      const auto j = static_cast<std::size_t>(order_[k]);
      node.mass += src_.m[j];
      moment += src_.m[j] * Vec3(src_.x[j], src_.y[j], src_.z[j]);
      node.max_radius = std::max(node.max_radius, src_.s[j]);
    }
    node.com = node.mass > 0 ? Vec3(moment / node.mass) : centre;
    node.offset = (node.com - centre).norm();
    if (end - begin > static_cast<std::size_t>(leaf_size_) && depth < 48) {
      node.leaf = false;
      const auto bounds = partition(centre, begin, end);
      for (std::size_t c = 0; c < 8; ++c) {
        if (bounds[c + 1] == bounds[c]) continue;
        const Vec3 offset((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
        node.child[c] = build(centre + 0.5 * half * offset, 0.5 * half, bounds[c], bounds[c + 1], depth + 1);
      }
    }
    nodes_[static_cast<std::size_t>(index)] = node;
    return index;
  }

  /// Stable partition of order_[begin, end) into the 8 octants about `centre`; returns the 9 bounds.
  std::array<std::size_t, 9> partition(const Vec3& centre, std::size_t begin, std::size_t end) {
    std::array<std::vector<int>, 8> bins;
    for (std::size_t k = begin; k < end; ++k) {
      const auto j = static_cast<std::size_t>(order_[k]);
      const std::size_t c = (src_.x[j] >= centre.x() ? 1u : 0u) | (src_.y[j] >= centre.y() ? 2u : 0u) |
                            (src_.z[j] >= centre.z() ? 4u : 0u);
      bins[c].push_back(order_[k]);
    }
    std::array<std::size_t, 9> bounds{};
    bounds[0] = begin;
    std::size_t k = begin;
    for (std::size_t c = 0; c < 8; ++c) {
      for (const int j : bins[c]) order_[k++] = j;
      bounds[c + 1] = k;
    }
    return bounds;
  }

  const Sources& src_;
  int leaf_size_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

/// Calls f(i, a_i) for each listed particle, in parallel; each a_i is summed by one thread in a fixed order.
template <typename F>
void for_each_acceleration(const Sources& src, std::span<const int> targets, const SelfGravityOptions& o, F&& f) {
  const auto n = static_cast<long long>(targets.size());
  if (o.method == GravityMethod::direct) {
#pragma omp parallel for schedule(static)
    for (long long k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(targets[static_cast<std::size_t>(k)]);
      f(i, direct_acceleration(src, i, o.g_m3_kg_s2));
    }
    return;
  }
  const Octree tree(src, o.leaf_size);
#pragma omp parallel for schedule(static)
  for (long long k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(targets[static_cast<std::size_t>(k)]);
    f(i, tree.acceleration(i, o.opening_angle, o.g_m3_kg_s2));
  }
}

/// Rotation by the angle |ω| τ about ω (Rodrigues' formula).
Mat3 rigid_turn(const Vec3& spin_rad_s, double tau_s) {
  const double angle = spin_rad_s.norm() * tau_s;
  if (angle == 0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, spin_rad_s.normalized()).toRotationMatrix();
}

/// Angular velocity ω = I⁻¹L of the listed particles as point masses about their centre of mass
/// (for a rigid rotation v = ω × d, L = Σ m d × v equals I ω with this I exactly).
Vec3 rigid_spin_rad_s(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const double> m,
                      std::span<const int> listed) {
  double mass = 0;
  Vec3 centre = Vec3::Zero(), drift = Vec3::Zero();
  for (const int k : listed) {
    const auto i = static_cast<std::size_t>(k);
    mass += m[i], centre += m[i] * x[i], drift += m[i] * v[i];
  }
  if (mass == 0) return Vec3::Zero();
  centre /= mass, drift /= mass;
  Mat3 inertia = Mat3::Zero();
  Vec3 momentum = Vec3::Zero();
  for (const int k : listed) {
    const auto i = static_cast<std::size_t>(k);
    const Vec3 d = x[i] - centre;
    inertia += m[i] * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
    momentum += m[i] * d.cross(v[i] - drift);
  }
  return inertia.ldlt().solve(momentum);
}

}  // namespace

GravityMethod gravity_method_from_name(const std::string& name) {
  if (name == "direct") return GravityMethod::direct;
  if (name == "tree") return GravityMethod::tree;
  throw InputError(InputProblem{"", "gravity", "'" + name + "'", "direct or tree"});
}

SelfGravity::SelfGravity(std::vector<double> radius_m, SelfGravityOptions options)
    : radius_m_(std::move(radius_m)), options_(options) {
  if (options_.refresh_interval < 1)
    throw InputError(InputProblem{"", "gravity_refresh", std::to_string(options_.refresh_interval), ">= 1"});
  if (!(options_.opening_angle > 0 && options_.opening_angle < 1.5))
    throw InputError(InputProblem{"", "opening_angle", std::to_string(options_.opening_angle), "in (0, 1.5)"});
}

void SelfGravity::add_forces(const ForceContext& context, std::span<Vec3> force_N) const {
  if (radius_m_.size() != context.position_m.size())
    throw Error(ExitCode::internal, "self_gravity: radius list does not match the particle count");
  if (options_.refresh_interval <= 1) {
    const Sources src(context.position_m, context.mass_kg, radius_m_);
    for_each_acceleration(src, context.moving, options_,
                          [&](std::size_t i, const Vec3& a) { force_N[i] += src.m[i] * a; });
    return;
  }
  const bool due = refreshed_step_ < 0 || context.step < refreshed_step_ ||
                   context.step - refreshed_step_ >= options_.refresh_interval;
  if (due) refresh(context);
  const Mat3 turn = rigid_turn(spin_rad_s_, context.time_s - refreshed_time_s_);
  const auto n = static_cast<long long>(context.moving.size());
#pragma omp parallel for schedule(static)
  for (long long k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(context.moving[static_cast<std::size_t>(k)]);
    force_N[i] += context.mass_kg[i] * (turn * acceleration_m_s2_[i]);
  }
}

void SelfGravity::refresh(const ForceContext& context) const {
  const Sources src(context.position_m, context.mass_kg, radius_m_);
  std::vector<Vec3> exact(context.position_m.size(), Vec3::Zero());
  for_each_acceleration(src, context.moving, options_, [&](std::size_t i, const Vec3& a) { exact[i] = a; });
  if (refreshed_step_ >= 0 && context.step > refreshed_step_) {
    const Mat3 turn = rigid_turn(spin_rad_s_, context.time_s - refreshed_time_s_);
    double worst2 = 0, sum2 = 0;
    for (const int m : context.moving) {
      const auto i = static_cast<std::size_t>(m);
      worst2 = std::max(worst2, (turn * acceleration_m_s2_[i] - exact[i]).squaredNorm());
      sum2 += exact[i].squaredNorm();
    }
    const double rms2 = sum2 / static_cast<double>(std::max<std::size_t>(1, context.moving.size()));
    if (rms2 > 0) max_prediction_error_ = std::max(max_prediction_error_, std::sqrt(worst2 / rms2));
  }
  acceleration_m_s2_ = std::move(exact);
  spin_rad_s_ = rigid_spin_rad_s(context.position_m, context.velocity_m_s, context.mass_kg, context.moving);
  refreshed_step_ = context.step;
  refreshed_time_s_ = context.time_s;
}

std::vector<Vec3> self_gravity_accelerations(std::span<const Vec3> position_m, std::span<const double> mass_kg,
                                             std::span<const double> radius_m, const SelfGravityOptions& options) {
  const Sources src(position_m, mass_kg, radius_m);
  std::vector<int> all(position_m.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<Vec3> a(position_m.size(), Vec3::Zero());
  for_each_acceleration(src, all, options, [&](std::size_t i, const Vec3& ai) { a[i] = ai; });
  return a;
}

double self_gravity_potential_J(std::span<const Vec3> position_m, std::span<const double> mass_kg,
                                std::span<const double> radius_m, double g_m3_kg_s2) {
  double u = 0;
  for (std::size_t i = 0; i < position_m.size(); ++i) {
    for (std::size_t j = i + 1; j < position_m.size(); ++j) {
      const double r = (position_m[j] - position_m[i]).norm(), big_r = radius_m[i] + radius_m[j];
      // −G m m / r outside contact; inside, the uniform-sphere potential (3R² − r²)/(2R³) (continuous at R).
      const double inv = r >= big_r ? 1.0 / r : (3 * big_r * big_r - r * r) / (2 * big_r * big_r * big_r);
      u -= g_m3_kg_s2 * mass_kg[i] * mass_kg[j] * inv;
    }
  }
  return u;
}

}  // namespace tidepile::dem
