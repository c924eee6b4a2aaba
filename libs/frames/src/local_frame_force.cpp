#include "tidepile/frames/local_frame_force.hpp"

#include <fmt/format.h>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/frames/forcing.hpp"
#include "tidepile/frames/forcing_artifact.hpp"

namespace tidepile::frames {

namespace {

constexpr unsigned kFull = 1, kSelf = 2, kTidal = 4, kCentrifugal = 8, kLtif = 16, kCoriolis = 32;

unsigned mask_of(const LocalTerms& t) {
  return (t.full_form ? kFull : 0u) | (t.self_gravity ? kSelf : 0u) | (t.tidal ? kTidal : 0u) |
         (t.centrifugal ? kCentrifugal : 0u) | (t.ltif ? kLtif : 0u) | (t.full_form && t.coriolis ? kCoriolis : 0u);
}

/// Paper Eq. 5 term by term, with the terms chosen at compile time.
template <unsigned Mask>
Vec3 acceleration(const SiteRecord& rec, const FrameInstant& f, const Vec3& r, const Vec3& v) {
  if constexpr ((Mask & kFull) == 0) {
    // Uniform form (paper Eq. 7): F_E of the enabled terms, the same for every grain.
    Vec3 a = Vec3::Zero();
    if constexpr (Mask & kSelf) a += rec.self_gravity;
    if constexpr (Mask & kTidal) a += tidal(rec.gm_m3_s2, f.planet, rec.site_position, f.com_acceleration);
    if constexpr (Mask & kCentrifugal) a += centrifugal(f.omega, rec.site_position);
    if constexpr (Mask & kLtif) a += ltif(f.omega_dot, rec.site_position);
    (void)r;
    (void)v;
    return a;
  } else {
    const Vec3 p = rec.site_position + r;  // the grain from the centre of mass
    Vec3 a = Vec3::Zero();
    if constexpr (Mask & kSelf) a += rec.self_gravity + rec.self_gravity_gradient * r;  // F_A to first order in r
    if constexpr (Mask & kTidal) a += tidal(rec.gm_m3_s2, f.planet, p, f.com_acceleration);
    if constexpr (Mask & kCentrifugal) a += centrifugal(f.omega, p);
    if constexpr (Mask & kLtif) a += ltif(f.omega_dot, p);
    if constexpr (Mask & kCoriolis) a += coriolis(f.omega, v);
    (void)v;
    return a;
  }
}

/// [w×], the matrix of the cross product w × r.
Mat3 cross_matrix(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

/// ∂a/∂r of the position-dependent terms of paper Eq. 5 at the site: a(l + r) = a(l) + A r exactly
/// for centrifugal −[ω×]²p and LTIF −[dω/dt×]p, to first order for F_A (as recorded) and for the
/// tide, whose gradient GM (3 d̂d̂ᵀ − I)/|d|³ (d = planet − site) leaves (3/2) GM |r|²/|d|⁴ out.
template <unsigned Mask>
Mat3 acceleration_gradient(const SiteRecord& rec, const FrameInstant& f) {
  Mat3 a = Mat3::Zero();
  if constexpr (Mask & kSelf) a += rec.self_gravity_gradient;
  if constexpr (Mask & kTidal) {
    const Vec3 d = f.planet - rec.site_position;
    const double distance = d.norm();
    const Vec3 u = d / distance;
    a += rec.gm_m3_s2 / (distance * distance * distance) * (3.0 * u * u.transpose() - Mat3::Identity());
  }
  if constexpr (Mask & kCentrifugal) a -= cross_matrix(f.omega) * cross_matrix(f.omega);
  if constexpr (Mask & kLtif) a -= cross_matrix(f.omega_dot);
  return a;
}

template <unsigned Mask>
class LocalFrameForce final : public dem::ForceTerm {
 public:
  LocalFrameForce(const SiteRecord& record, const LocalTerms& terms, const ForcingClock& clock)
      : interpolant_(record), terms_(terms), clock_(clock) {}
  [[nodiscard]] std::string name() const override { return "local_frame(" + terms_.describe() + ")"; }
  [[nodiscard]] bool per_grain() const override { return true; }  // a0 + A r − 2ω×v of the grain's own r, v
  /// The field over the pile is affine in r (plus Coriolis): a0 + A r − 2ω×v, with a0 and A
  /// evaluated once per step at the site, so a grain costs a matrix–vector product.
  void add_forces(const dem::ForceContext& c, std::span<Vec3> force_N) const override {
    const FrameInstant f = interpolant_.at(clock_.forcing_time(c.time_s));
    const SiteRecord& rec = interpolant_.record();
    const Vec3 a0 = acceleration<Mask>(rec, f, Vec3::Zero(), Vec3::Zero());
    if constexpr ((Mask & kFull) == 0) {
      for (const int i : c.moving) force_N[static_cast<std::size_t>(i)] += c.mass_kg[static_cast<std::size_t>(i)] * a0;
    } else {
      const Mat3 gradient = acceleration_gradient<Mask>(rec, f);
      for (const int m : c.moving) {
        const auto i = static_cast<std::size_t>(m);
        Vec3 a = a0 + gradient * c.position_m[i];
        if constexpr (Mask & kCoriolis) a += coriolis(f.omega, c.velocity_m_s[i]);
        force_N[i] += c.mass_kg[i] * a;
      }
    }
  }

 private:
  SiteInterpolant interpolant_;
  LocalTerms terms_;
  ForcingClock clock_;
};

template <unsigned Mask>
std::unique_ptr<dem::ForceTerm> make_if(unsigned mask, const SiteRecord& r, const LocalTerms& t,
                                        const ForcingClock& c) {
  if constexpr (Mask == 64) {
    return nullptr;
  } else {
    if (mask == Mask) return std::make_unique<LocalFrameForce<Mask>>(r, t, c);
    return make_if<Mask + 1>(mask, r, t, c);
  }
}

template <unsigned Mask>
Vec3 acceleration_if(unsigned mask, const SiteRecord& rec, const FrameInstant& f, const Vec3& r, const Vec3& v) {
  if constexpr (Mask == 64) {
    return Vec3::Zero();
  } else {
    if (mask == Mask) return acceleration<Mask>(rec, f, r, v);
    return acceleration_if<Mask + 1>(mask, rec, f, r, v);
  }
}

}  // namespace

std::string LocalTerms::describe() const {
  std::string out = full_form ? "full:" : "uniform:";
  for (const auto& [on, name] : {std::pair{self_gravity, "self_gravity"},
                                 {tidal, "tidal"},
                                 {centrifugal, "centrifugal"},
                                 {ltif, "ltif"},
                                 {full_form && coriolis, "coriolis"}})
    if (on) out += std::string(name) + ",";
  if (out.back() == ',') out.pop_back();
  return out;
}

SiteRecord read_site_record(const std::filesystem::path& forcing_file, const std::string& key) {
  const artifact::Reader f(forcing_file, forcing_layout());
  if (!f.has("/sites/" + key)) {
    std::string known;
    for (const auto& k : f.members("/sites")) known += (known.empty() ? "" : ", ") + k;
    throw InputError(InputProblem{forcing_file.string(), "site", "'" + key + "'", "one of its sites: " + known});
  }
  const std::string g = "/sites/" + key + "/";
  SiteRecord r;
  r.gm_m3_s2 = f.scalar("/gm");
  r.time_s = f.vector("/time");
  r.effective_gravity = f.matrix(g + "effective_gravity");
  r.omega = f.matrix(g + "omega");
  r.omega_dot = f.matrix(g + "omega_dot");
  r.planet_position = f.matrix(g + "planet_position");
  r.com_acceleration = f.matrix(g + "com_acceleration");
  r.self_gravity = f.vector(g + "self_gravity");
  r.self_gravity_gradient = f.matrix(g + "self_gravity_gradient");
  r.site_position = f.vector(g + "position_loc");
  return r;
}

SiteInterpolant::SiteInterpolant(const SiteRecord& r)
    : record_(r),
      effective_(r.time_s, r.effective_gravity),
      omega_(r.time_s, r.omega, r.omega_dot),
      omega_dot_(r.time_s, r.omega_dot),
      planet_(r.time_s, r.planet_position),
      com_acceleration_(r.time_s, r.com_acceleration) {}

FrameInstant SiteInterpolant::at(double t) const {
  return {effective_.at(t), omega_.at(t), omega_dot_.at(t), planet_.at(t), com_acceleration_.at(t)};
}

Vec3 local_acceleration(const SiteRecord& record, const FrameInstant& frame, const LocalTerms& terms, const Vec3& r,
                        const Vec3& v) {
  return acceleration_if<0>(mask_of(terms), record, frame, r, v);
}

std::unique_ptr<dem::ForceTerm> make_local_frame_force(const SiteRecord& record, const LocalTerms& terms,
                                                       const ForcingClock& clock) {
  return make_if<0>(mask_of(terms), record, terms, clock);
}

}  // namespace tidepile::frames
