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

template <unsigned Mask>
class LocalFrameForce final : public dem::ForceTerm {
 public:
  LocalFrameForce(const SiteRecord& record, const LocalTerms& terms, const ForcingClock& clock)
      : interpolant_(record), terms_(terms), clock_(clock) {}
  [[nodiscard]] std::string name() const override { return "local_frame(" + terms_.describe() + ")"; }
  void add_forces(const dem::ForceContext& c, std::span<Vec3> force_N) const override {
    const FrameInstant f = interpolant_.at(clock_.forcing_time(c.time_s));
    const SiteRecord& rec = interpolant_.record();
    const auto n = static_cast<std::ptrdiff_t>(force_N.size());
    if constexpr ((Mask & kFull) == 0) {
      const Vec3 a = acceleration<Mask>(rec, f, Vec3::Zero(), Vec3::Zero());
      for (std::ptrdiff_t i = 0; i < n; ++i) force_N[i] += c.mass_kg[i] * a;
    } else {
#pragma omp parallel for schedule(static) if (n > 4096)
      for (std::ptrdiff_t i = 0; i < n; ++i)
        force_N[i] += c.mass_kg[i] * acceleration<Mask>(rec, f, c.position_m[i], c.velocity_m_s[i]);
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
