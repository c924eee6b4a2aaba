#include "tidepile/local/local_artifact.hpp"

namespace tidepile::local {

using artifact::DType;

const artifact::Layout& local_layout() {
  static const artifact::Layout layout = artifact::with_rows(
      artifact::Layout{
          "tidepile.local",
          2,
          "A sandpile driven through the encounter in the LOC frame of a site (paper §3.3). Positions in LOC with the "
          "floor plane at z = 0 under the pile's axis; simulation time t = 0 at the start of the re-equilibration, "
          "forcing time = the flyby record's (0 at perigee).",
          {
              {"/series/time", DType::f64, {-1}, "s", "simulation time of each energy sample", true, true},
              {"/series/forcing_time", DType::f64, {-1}, "s", "forcing time (from perigee)", true, true},
              {"/series/kinetic_translational", DType::f64, {-1}, "J", "translational kinetic energy", true, true},
              {"/series/kinetic_rotational", DType::f64, {-1}, "J", "rotational kinetic energy", true, true},
              {"/series/max_speed", DType::f64, {-1}, "m/s", "largest free-grain speed", true, true},
              {"/series/planet_distance", DType::f64, {-1}, "m", "planet - centre of mass", true, true},
              {"/series/energy_balance",
               DType::f64,
               {-1},
               "J",
               "kinetic + spring + dissipated - external work: constant up to the integration error",
               true,
               true},
              {"/series/slope_angle",
               DType::f64,
               {-1},
               "rad",
               "slope angle θ of the effective gravity F_E at the site (paper Eq. 7), as it drives the pile",
               false,
               true},
              {"/snapshot_times", DType::f64, {-1, 2}, "s", "simulation and forcing time of each snapshot"},
              {"/snapshots/*/position", DType::f64, {-1, 3}, "m", "grain centres", false, true},
              {"/snapshots/*/velocity", DType::f64, {-1, 3}, "m/s", "grain velocities", false, true},
              {"/grains/radius", DType::f64, {-1}, "m", ""},
              {"/grains/mass", DType::f64, {-1}, "kg", ""},
              {"/grains/fixed", DType::u8, {-1}, "1", "1: floor sphere"},
              {"/grains/id", DType::i64, {-1}, "1", "stable ids (those of sandpile.h5)"},
              {"/final/position", DType::f64, {-1, 3}, "m", "final state"},
              {"/final/velocity", DType::f64, {-1, 3}, "m/s", "final state"},
              {"/final/spin", DType::f64, {-1, 3}, "rad/s", "final state"},
              {"/window/start_time", DType::f64, {}, "s", "forcing time at which the window starts"},
              {"/window/end_time", DType::f64, {}, "s", "forcing time at which it ends"},
              {"/window/hold",
               DType::f64,
               {},
               "s",
               "re-equilibration under the forcing at the start, before the window"},
              {"/window/quiet_start_time",
               DType::f64,
               {},
               "s",
               "simulated time of the quiet start (damped, before the hold; 0: none): not in /series"},
              {"/window/quiet_start_kinetic_energy",
               DType::f64,
               {},
               "J",
               "free grains' kinetic energy at the end of the quiet start"},
              {"/window/dt", DType::f64, {}, "s", "time step"},
              {"/window/mode", DType::str, {}, "", "'flyby', or 'no_flyby' (forcing held at its start value)"},
              {"/terms", DType::str, {}, "", "the form and the terms of the equation of motion that act"},
              {"/summary/hold_max_kinetic_energy",
               DType::f64,
               {},
               "J",
               "largest total kinetic energy in the hold, before the window: the pile's noise floor"},
              {"/summary/max_kinetic_energy", DType::f64, {}, "J", "largest total kinetic energy in the window"},
              {"/summary/integrated_fraction",
               DType::f64,
               {},
               "1",
               "fraction of the run's steps integrated (1 without quiescence; the rest the pile slept)"},
              {"/summary/naps", DType::f64, {}, "1", "times the pile fell asleep (quiescence)"},
              {"/summary/forcing_time_of_max_kinetic_energy", DType::f64, {}, "s", "its forcing time"},
              {"/summary/final_kinetic_energy", DType::f64, {}, "J", "at the end"},
              {"/summary/max_speed", DType::f64, {}, "m/s", "largest grain speed in the window"},
              {"/summary/max_displacement", DType::f64, {}, "m", "largest free-grain displacement over the window"},
              {"/summary/max_displacement_over_radius", DType::f64, {}, "1", "the same in grain radii"},
              {"/summary/displaced_grains", DType::f64, {}, "1", "free grains displaced by more than 0.1 radius"},
          }},
      {{"/series/", "series_samples"}, {"/grains/", "grains"}, {"/final/", "grains"}, {"/snapshots/*/", "grains"}});
  return layout;
}

}  // namespace tidepile::local
