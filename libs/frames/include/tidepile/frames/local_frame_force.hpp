#pragma once
// The non-inertial forcing of a sandpile in the LOC frame of a surface site (paper Eq. 5; SPEC §2)
// as a force term of the DEM engine. Either the full equation, evaluated at each grain's l + r
// with its velocity, or the uniform approximation F_E(t) (paper Eq. 7). Every term can be
// switched off; the combination is fixed at compile time, so an absent term costs nothing.
#include <filesystem>
#include <memory>
#include <string>

#include "tidepile/core/vec.hpp"
#include "tidepile/dem/force_terms.hpp"
#include "tidepile/frames/interpolation.hpp"

namespace tidepile::frames {

/// One site's forcing record (forcing.h5 /sites/<key>/), in LOC axes.
struct SiteRecord {
  double gm_m3_s2 = 0;
  VecX time_s;                 ///< forcing times (flyby record's)
  MatN3 effective_gravity;     ///< F_E at the site
  MatN3 omega, omega_dot;      ///< ω, dω/dt
  MatN3 planet_position;       ///< planet − centre of mass
  MatN3 com_acceleration;      ///< d²R_C/dt²
  Vec3 self_gravity;           ///< F_A at the site
  Mat3 self_gravity_gradient;  ///< ∂F_A/∂r (homogeneous ellipsoid)
  Vec3 site_position;          ///< l from the centre of mass
};

/// Reads one site of forcing.h5 (its group key, e.g. "p_y"); InputError naming the file and the
/// missing site or dataset otherwise.
SiteRecord read_site_record(const std::filesystem::path& forcing_file, const std::string& site_key);

/// Which terms act. In the uniform form the enabled terms are those of F_E at the site (no Coriolis).
struct LocalTerms {
  bool full_form = true;
  bool self_gravity = true;
  bool tidal = true;
  bool centrifugal = true;
  bool ltif = true;
  bool coriolis = true;
  [[nodiscard]] std::string describe() const;
};

/// Maps simulation time to forcing time: t_f = start + max(0, t − hold) (the pile first
/// re-equilibrates for `hold` under the forcing at `start`); `frozen` keeps t_f = start throughout
/// (the reference run without flyby).
struct ForcingClock {
  double start_s = 0;
  double hold_s = 0;
  bool frozen = false;
  [[nodiscard]] double forcing_time(double sim_time_s) const {
    return frozen ? start_s : start_s + std::max(0.0, sim_time_s - hold_s);
  }
};

/// The state of the frame at one forcing time, interpolated from the record.
struct FrameInstant {
  Vec3 effective, omega, omega_dot, planet, com_acceleration;
};

/// Cubic Hermite interpolation of a site record (ω with its recorded derivative).
class SiteInterpolant {
 public:
  explicit SiteInterpolant(const SiteRecord& record);
  [[nodiscard]] FrameInstant at(double forcing_time_s) const;
  [[nodiscard]] const SiteRecord& record() const { return record_; }

 private:
  SiteRecord record_;
  CubicSeries effective_, omega_, omega_dot_, planet_, com_acceleration_;
};

/// The acceleration of a grain at r (from the LOC origin) with velocity v, by the enabled terms.
Vec3 local_acceleration(const SiteRecord& record, const FrameInstant& frame, const LocalTerms& terms, const Vec3& r,
                        const Vec3& v);

/// The DEM force term (one instantiation per combination of terms, chosen by make_local_frame_force).
std::unique_ptr<dem::ForceTerm> make_local_frame_force(const SiteRecord& record, const LocalTerms& terms,
                                                       const ForcingClock& clock);

}  // namespace tidepile::frames
