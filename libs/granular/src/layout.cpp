#include "tidepile/granular/layout.hpp"

#include <yaml-cpp/yaml.h>

#include "tidepile/core/error.hpp"

namespace tidepile::granular {

using artifact::DType;

const artifact::Layout& sandpile_layout() {
  static const artifact::Layout layout = artifact::with_rows(
      artifact::Layout{
          "tidepile.sandpile",
          1,
          "Settled sandpile on a rigid rough floor (paper §2.1, Fig. 1), in the local frame: floor plane z = 0, "
          "z up (against gravity), pile on the z axis. /grains holds the free grains first (fixed = 0, ids 0..N-1 in "
          "release order), then the fixed floor spheres (fixed = 1): the free grains by recursive bisection, the floor "
          "along a Morton curve (the order the engine runs fastest in; look grains up by id). Protocol in "
          "docs/sandpile.md",
          {
              {"/grains/position", DType::f64, {-1, 3}, "m", "sphere centres"},
              {"/grains/velocity", DType::f64, {-1, 3}, "m/s", "velocities at the end of the build"},
              {"/grains/spin", DType::f64, {-1, 3}, "rad/s", "angular velocities at the end of the build"},
              {"/contacts/id_p",
               DType::i64,
               {-1},
               "1",
               "pair contacts at the end of the build: first grain's id",
               false},
              {"/contacts/id_q", DType::i64, {-1}, "1", "second grain's id", false},
              {"/contacts/tangential_spring", DType::f64, {-1, 3}, "m", "tangential spring S (SPEC §4)", false},
              {"/contacts/rolling_spring", DType::f64, {-1, 3}, "rad", "rolling spring θ (held and SDS models)", false},
              {"/grains/radius", DType::f64, {-1}, "m", "radii"},
              {"/grains/mass", DType::f64, {-1}, "kg", "masses"},
              {"/grains/inertia", DType::f64, {-1}, "kg m^2", "moments of inertia about the centre (2/5 m r^2)"},
              {"/grains/fixed", DType::u8, {-1}, "1", "1: rigid floor sphere (never moves), 0: free grain"},
              {"/grains/id", DType::i64, {-1}, "1", "stable ids"},
              {"/material/name", DType::str, {}, "", "material name (SPEC §3 preset or 'custom')"},
              {"/material/mu_s", DType::f64, {}, "1", "static friction coefficient"},
              {"/material/mu_r", DType::f64, {}, "1", "rolling friction coefficient"},
              {"/material/mu_t", DType::f64, {}, "1", "twisting friction coefficient"},
              {"/material/eps_n", DType::f64, {}, "1", "normal coefficient of restitution"},
              {"/material/eps_t", DType::f64, {}, "1", "tangential coefficient of restitution"},
              {"/material/k_n", DType::f64, {}, "kg/s^2", "normal spring constant"},
              {"/material/k_t", DType::f64, {}, "kg/s^2", "tangential spring constant"},
              {"/material/ground", DType::str, {}, "", "material of the floor plane beyond the rough disk"},
              {"/material/floor",
               DType::str,
               {},
               "",
               "material of the rigid floor spheres: 'ground' (/material/ground) or 'pile' (/material/name); absent in "
               "piles built before 2026-12-13 (their parameters' floor_material says it)",
               false},
              {"/material/density", DType::f64, {}, "kg/m^3", "grain density (free grains and floor)"},
              {"/gravity", DType::f64, {3}, "m/s^2", "uniform gravity the pile was built and settled under"},
              {"/radii/min", DType::f64, {}, "m", "lower bound of the truncated power law"},
              {"/radii/max", DType::f64, {}, "m", "upper bound"},
              {"/radii/mean", DType::f64, {}, "m", "mean the exponent was solved for"},
              {"/radii/exponent", DType::f64, {}, "1", "q of p(r) ∝ r^q on [min, max], solved for the mean"},
              {"/radii/seed",
               DType::i64,
               {1},
               "1",
               "seed of the xoshiro256** stream the radii and the release-site jitter came from"},
              {"/floor/plane_point", DType::f64, {3}, "m", "a point of the floor plane wall"},
              {"/floor/plane_normal", DType::f64, {3}, "1", "its unit normal (up)"},
              {"/floor/disk_radius", DType::f64, {}, "m", "radius of the disk the floor spheres are packed in"},
              {"/floor/sphere_count", DType::i64, {1}, "1", "number of floor spheres"},
              {"/floor/coverage",
               DType::f64,
               {},
               "1",
               "fraction of the disk covered by the spheres' equatorial sections"},
              {"/floor/mean_top",
               DType::f64,
               {},
               "m",
               "mean height of the floor spheres' tops (pile heights start here)"},
              {"/build/time", DType::f64, {-1}, "s", "simulated time of each history sample", true, true},
              {"/build/kinetic_energy",
               DType::f64,
               {-1},
               "J",
               "total kinetic energy (translation + rotation)",
               true,
               true},
              {"/build/kinetic_energy_translational",
               DType::f64,
               {-1},
               "J",
               "its translational part (the settling criterion uses it per grain)",
               true,
               true},
              {"/build/ledger_drift",
               DType::f64,
               {-1},
               "J",
               "energy-ledger drift so far: kinetic + springs + dissipated - external work, less the rebuilds' changes",
               true,
               true},
              {"/build/dissipated", DType::f64, {-1}, "J", "energy dissipated by the contacts so far", true, true},
              {"/build/external_work", DType::f64, {-1}, "J", "work done by gravity so far", true, true},
              {"/build/phase",
               DType::i32,
               {-1},
               "1",
               "0: pouring (funnel in place), 1: funnel removed (settling)",
               true,
               true},
              {"/build/dt", DType::f64, {}, "s", "time step"},
              {"/build/contact_duration", DType::f64, {}, "s", "t_c of the two smallest grains (SRM12 eq. 36-38)"},
              {"/build/steps", DType::i64, {1}, "1", "steps of the whole build"},
              {"/build/pour_end", DType::str, {}, "", "how the pour ended (funnel drained) and the funnel's lifts"},
              {"/build/pour_end_time", DType::f64, {}, "s", "time the funnel was removed"},
              {"/build/released_through_funnel", DType::f64, {}, "1", "grains released into the funnel (all of them)"},
              {"/build/funnel_lifts",
               DType::f64,
               {},
               "1",
               "times the funnel was lifted (the pile had reached the outlet)"},
              {"/build/last_release_time", DType::f64, {}, "s", "time the last grain was released (settling starts)"},
              {"/build/releases", DType::f64, {}, "1", "scene rebuilds that released grains"},
              {"/build/energy_balance_error",
               DType::f64,
               {},
               "J",
               "sum over the stretches between scene rebuilds of |drift of kinetic + springs + dissipated - external "
               "work|"},
              {"/build/energy_turnover", DType::f64, {}, "J", "kinetic + dissipated + |external work| at the end"},
              {"/build/settled_time", DType::f64, {}, "s", "time the settling criterion was met (end of the build)"},
              {"/build/funnel/initial_outlet_height",
               DType::f64,
               {},
               "m",
               "outlet plane above the floor plane at the start"},
              {"/build/funnel/lift_step", DType::f64, {}, "m", "how far the funnel was lifted each time"},
              {"/build/funnel/outlet_height",
               DType::f64,
               {},
               "m",
               "outlet plane above the floor plane at the funnel's removal"},
              {"/build/funnel/outlet_radius", DType::f64, {}, "m", "outlet radius"},
              {"/build/funnel/top_radius", DType::f64, {}, "m", "cone top = hopper radius"},
              {"/build/funnel/cone_height", DType::f64, {}, "m", "cone length along the axis"},
              {"/build/funnel/hopper_height", DType::f64, {}, "m", "cylinder length holding the release layers"},
              {"/summary/free_grains", DType::f64, {}, "1", "number of free grains"},
              {"/summary/floor_grains", DType::f64, {}, "1", "number of fixed floor spheres"},
              {"/summary/height", DType::f64, {}, "m", "highest grain top above the floor top"},
              {"/summary/base_radius", DType::f64, {}, "m", "95th percentile of grain reach from the pile axis"},
              {"/summary/cone_base_radius", DType::f64, {}, "m", "radius where the fitted cone meets the floor top"},
              {"/summary/slope_angle_deg", DType::f64, {}, "deg", "mean slope angle θ_S of the fitted cone"},
              {"/summary/slope_angle_stderr_deg", DType::f64, {}, "deg", "standard error of θ_S from the fit"},
              {"/summary/surface_grains", DType::f64, {}, "1", "grains with no free grain straight above"},
              {"/summary/fitted_grains", DType::f64, {}, "1", "surface grains in the fit band"},
              {"/summary/coordination_number", DType::f64, {}, "1", "contacts per free grain"},
              {"/summary/solid_fraction",
               DType::f64,
               {},
               "1",
               "solid (packing) fraction of the pile's core, sampled at Halton points (docs/sandpile.md); NaN: no core "
               "(a "
               "mound lower than four radii); absent in piles built before it",
               false,
               false,
               {},
               true},
              {"/summary/max_overlap_fraction", DType::f64, {}, "1", "largest overlap / smaller radius"},
              {"/summary/max_distance_from_centre",
               DType::f64,
               {},
               "m",
               "largest horizontal distance of a free-grain centre from the floor centre (compare /floor/disk_radius)"},
              {"/summary/kinetic_energy_per_grain",
               DType::f64,
               {},
               "J",
               "translational kinetic energy per free grain at the end"},
              {"/summary/settled_time", DType::f64, {}, "s", "simulated time of the whole build"},
          }},
      {{"/grains/", "grains"}, {"/contacts/", "contacts"}, {"/build/", "build_samples"}});
  return layout;
}

dem::RestartState pile_contacts(const artifact::Reader& r) {
  dem::RestartState contacts;
  if (!r.has("/contacts/id_p")) return contacts;
  contacts.pair_id_p = from_id_vector(r.vector<std::int64_t>("/contacts/id_p"));
  contacts.pair_id_q = from_id_vector(r.vector<std::int64_t>("/contacts/id_q"));
  contacts.pair_tangential_spring_m = r.matrix("/contacts/tangential_spring");
  contacts.pair_rolling_spring_rad = r.matrix("/contacts/rolling_spring");
  return contacts;
}

bool floor_of_ground_material(const artifact::Reader& r) {
  std::string floor;
  if (r.has("/material/floor")) {
    floor = r.string("/material/floor");
  } else {
    const YAML::Node parameters = YAML::Load(r.provenance().parameters_yaml);
    if (parameters["floor_material"]) floor = parameters["floor_material"].as<std::string>();
  }
  if (floor != "ground" && floor != "pile")
    throw InputError(InputProblem{r.path().string(), "/material/floor", floor.empty() ? "absent" : "'" + floor + "'",
                                  "'ground' or 'pile' (rebuild the pile with tidepile-sandpile)"});
  return floor == "ground";
}

}  // namespace tidepile::granular
