#include "tidepile/local/local_artifact.hpp"

#include "tidepile/core/error.hpp"
#include "tidepile/restart/restart_state.hpp"

namespace tidepile::local {

using artifact::DType;

namespace {
artifact::Layout with_quiet_start(artifact::Layout layout) {
  for (auto& spec : quiet_start_datasets()) layout.datasets.push_back(std::move(spec));
  return layout;
}
}  // namespace

const artifact::Layout& local_layout() {
  static const artifact::Layout layout = artifact::with_rows(
      with_quiet_start(artifact::Layout{
          "tidepile.local",
          3,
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
              {"/window/quiet_start_integrated_grain_fraction",
               DType::f64,
               {},
               "1",
               "grain-steps the quiet start integrated over its steps x free grains (below 1 with "
               "quiet_grain_kinetic_energy > 0)",
               false},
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
              {"/summary/integrated_grain_fraction",
               DType::f64,
               {},
               "1",
               "grain-steps integrated over free grains x steps (1 without quiescence; below integrated_fraction "
               "where grain quiescence held grains still)"},
              {"/summary/forcing_time_of_max_kinetic_energy", DType::f64, {}, "s", "its forcing time"},
              {"/summary/final_kinetic_energy", DType::f64, {}, "J", "at the end"},
              {"/summary/max_speed", DType::f64, {}, "m/s", "largest grain speed in the window"},
              {"/summary/max_displacement", DType::f64, {}, "m", "largest free-grain displacement over the window"},
              {"/summary/max_displacement_over_radius", DType::f64, {}, "1", "the same in grain radii"},
              {"/summary/displaced_grains", DType::f64, {}, "1", "free grains displaced by more than 0.1 radius"},
          }}),
      {{"/series/", "series_samples"}, {"/grains/", "grains"}, {"/final/", "grains"}, {"/snapshots/*/", "grains"}});
  return layout;
}

namespace {
constexpr const char* quiet_state_group = "/quiet_start/state";
}

Eigen::Vector4d outcome_vector(const QuietStartOutcome& q) {
  return {q.time_s, q.kinetic_energy_J, static_cast<double>(q.steps), q.moving_grain_steps};
}

QuietStartOutcome outcome_from(const Eigen::VectorXd& v) { return {v(0), v(1), static_cast<std::int64_t>(v(2)), v(3)}; }

std::vector<artifact::DatasetSpec> quiet_start_datasets() {
  std::vector<artifact::DatasetSpec> specs = restart::state_datasets(quiet_state_group);
  for (auto& spec : specs) {
    spec.required = false;
    spec.compressed = true;
    // its own row groups: the quiet start's contacts are not those of a checkpoint's /state
    if (!spec.rows.empty()) spec.rows = "quiet_start_" + spec.rows;
  }
  specs.push_back({"/quiet_start/outcome",
                   DType::f64,
                   {4},
                   "mixed",
                   "QuietStartOutcome: time (s), kinetic energy (J), steps, grain-steps integrated",
                   false});
  specs.push_back({"/quiet_start/fingerprint",
                   DType::str,
                   {},
                   "",
                   "what the quiet start depended on: a run with the same one may take it over (--in quiet_start)",
                   false});
  return specs;
}

void write_quiet_start(artifact::Writer& w, const QuietStartOutcome& q, const QuietStartState& kept) {
  restart::write_state(w, quiet_state_group, kept.state);
  w.write("/quiet_start/outcome", outcome_vector(q));
  w.write_string("/quiet_start/fingerprint", kept.fingerprint);
}

bool has_quiet_start(const artifact::Reader& r) { return r.has("/quiet_start/fingerprint"); }

std::pair<QuietStartOutcome, QuietStartState> read_quiet_start(const artifact::Reader& r) {
  if (!has_quiet_start(r))
    throw InputError(InputProblem{r.path().string(), "/quiet_start/fingerprint", "absent",
                                  "a local run with a quiet start (quiet_damping > 0)"});
  return {outcome_from(r.vector("/quiet_start/outcome")),
          QuietStartState{restart::read_state(r, quiet_state_group), r.string("/quiet_start/fingerprint")}};
}

}  // namespace tidepile::local
