// tidepile-params: the soft-sphere parameter helper (paper §2: "a separate code is provided to
// assist the user with configuring these parameters"). Prints a YAML report; writes no artifact.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <iostream>

#include "tidepile/cli/stage.hpp"
#include "tidepile/core/default_scene.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/dem/material.hpp"
#include "tidepile/dem/timestep.hpp"

using namespace tidepile;

namespace {

cli::StageSpec make_spec() {
  const dem::Material& base = dem::material_by_name("glass_beads");
  namespace scene = default_scene;
  cli::ParamTable t;
  t.choice("material", "glass_beads", {"gravel", "glass_beads", "smooth", "custom"},
           "soft-sphere material (paper Table 1); 'custom' uses the mu_*, eps_*, k_* below")
      .real("mu_s", "1", base.mu_s, "static friction coefficient (custom material)", cli::non_negative())
      .real("mu_r", "1", base.mu_r, "rolling friction coefficient (custom material)", cli::non_negative())
      .real("mu_t", "1", base.mu_t, "twisting friction coefficient (custom material)", cli::non_negative())
      .real("eps_n", "1", base.eps_n, "normal restitution (custom material)", {0.0, 1.0, true, false})
      .real("eps_t", "1", base.eps_t, "tangential restitution (custom material)", {0.0, 1.0, true, false})
      .real("k_n", "kg/s^2", base.k_n_kg_s2, "normal spring constant (custom material)", cli::positive())
      .real("k_t", "kg/s^2", base.k_t_kg_s2, "tangential spring constant (custom material)", cli::non_negative())
      .real("stiffness_scale", "1", 1.0, "factor applied to k_n and k_t of any material", cli::positive())
      .real("radius_min", "m", scene::grain_radius_min_m, "smallest grain radius", cli::positive())
      .real("radius_max", "m", scene::grain_radius_max_m, "largest grain radius", cli::positive())
      .real("density", "kg/m^3", scene::grain_density_kg_m3, "grain material density", cli::positive())
      .real("gravity", "m/s^2", scene::surface_gravity_m_s2, "gravity the pile rests under", cli::non_negative())
      .real("drop_height", "m", 0.05, "height grains fall from (funnel outlet above the pile)", cli::non_negative())
      .real("impact_speed", "m/s", 0.0, "largest expected speed; 0: free fall from drop_height", cli::non_negative())
      .real("pile_height", "m", 0.15, "height of the resting pile, for the static overlap", cli::non_negative())
      .real("packing_fraction", "1", 0.6, "solid fraction of the pile", {0.0, 1.0, true, false})
      .real("samples_per_contact", "1", 30.0, "steps per contact duration for the recommended dt", cli::at_least(10))
      .real("overlap_tolerance", "1", 0.01, "largest acceptable overlap / radius (SRM12: about 1%)", cli::positive());
  return {"params",
          "Soft-sphere contact constants, contact duration and time step for a granular scene",
          "Reports the dashpot coefficients C_n, C_t (Schwartz et al. 2012 eq. 15), the contact duration t_c "
          "(eq. 36-38), the recommended time step t_c/samples_per_contact, the leapfrog stability limit of the "
          "stiffest contact and the expected largest overlaps (eq. 4-5). With --check dt=VALUE it exits 2 and "
          "explains why when that time step is inconsistent with the scene.",
          std::move(t),
          {},
          nullptr,
          "",
          {{"--check", "dt=SECONDS", "Check a time step against the scene; exit 2 with the reasons if inconsistent"}}};
}

dem::Material material_from(const cli::Params& p) {
  p.require_selected({"mu_s", "mu_r", "mu_t", "eps_n", "eps_t", "k_n", "k_t"}, "material", "custom");
  dem::Material m = p.text("material") == "custom"
                        ? dem::Material{"custom",        p.real("mu_s"),  p.real("mu_r"), p.real("mu_t"),
                                        p.real("eps_n"), p.real("eps_t"), p.real("k_n"),  p.real("k_t")}
                        : dem::material_by_name(p.text("material"));
  m.k_n_kg_s2 *= p.real("stiffness_scale");
  m.k_t_kg_s2 *= p.real("stiffness_scale");
  return m;
}

dem::GrainScale scale_from(const cli::Params& p) {
  if (p.real("radius_min") > p.real("radius_max"))
    throw InputError(InputProblem{"parameters", "radius_min", fmt::format("{} m", p.real("radius_min")),
                                  fmt::format("at most radius_max = {} m", p.real("radius_max"))});
  const double speed =
      p.real("impact_speed") > 0 ? p.real("impact_speed") : std::sqrt(2.0 * p.real("gravity") * p.real("drop_height"));
  return {material_from(p),      p.real("radius_min"),       p.real("radius_max"),
          p.real("density"),     p.real("gravity"),          speed,
          p.real("pile_height"), p.real("packing_fraction"), p.real("samples_per_contact")};
}

std::string report_yaml(const dem::GrainScale& s, const dem::ContactReport& r) {
  const auto line = [](const char* key, double value, const char* unit, const char* doc) {
    return fmt::format("{}: {:.6g}  # [{}] {}\n", key, value, unit, doc);
  };
  std::string out = fmt::format("material: {}\n", s.material.name);
  out += line("k_n", s.material.k_n_kg_s2, "kg/s^2", "normal spring constant");
  out += line("k_t", s.material.k_t_kg_s2, "kg/s^2", "tangential spring constant");
  out += line("mass_min", r.mass_min_kg, "kg", "smallest grain");
  out += line("mass_max", r.mass_max_kg, "kg", "largest grain");
  out += line("reduced_mass_min", r.reduced_mass_min_kg, "kg", "two smallest grains: the shortest contact");
  out += line("C_n", r.c_n_kg_s, "kg/s", "normal dashpot of that contact (SRM12 eq. 15)");
  out += line("C_t", r.c_t_kg_s, "kg/s", "tangential dashpot of that contact");
  out += line("damping_ratio", r.damping_ratio, "1", "normal damping ratio xi");
  out += line("contact_duration", r.contact_duration_s, "s", "t_c (SRM12 eq. 36-38)");
  out += line("dt_recommended", r.dt_recommended_s, "s", "t_c / samples_per_contact");
  out += line("dt_coarsest", r.dt_coarsest_s, "s", "t_c / 10: never coarser (SRM12 eq. 39)");
  out += line("dt_stability_limit", r.dt_stability_s, "s", "leapfrog limit of the stiffest contact mode");
  out += line("stability_margin", r.dt_stability_s / r.dt_recommended_s, "1", "limit / recommended dt");
  out += line("impact_speed", s.impact_speed_m_s, "m/s", "speed used for the impact overlap");
  out += line("overlap_impact", r.overlap_impact, "1", "largest grain on a wall at impact speed, / radius");
  out += line("overlap_static", r.overlap_static, "1", "largest grain under the pile's weight, / radius");
  return out;
}

double parse_dt(const std::string& assignment) {
  cli::ParamTable check;
  check.real("dt", "s", 0.0, "time step to check", cli::positive());
  cli::Params p(check);
  p.apply_assignment(assignment);
  if (p.is_default("dt"))
    throw InputError(InputProblem{"command line", "--check", "'" + assignment + "'", "dt=SECONDS"});
  return p.real("dt");
}

void run(cli::StageContext& ctx) {
  const dem::GrainScale scale = scale_from(ctx.params);
  const dem::ContactReport report = dem::analyse_contacts(scale);
  std::cout << report_yaml(scale, report);
  // The recommended step itself is judged too: constants no time step can serve are said at once.
  for (const auto& problem : dem::check_timestep(report, report.dt_recommended_s, ctx.params.real("overlap_tolerance")))
    spdlog::warn("with the recommended dt: {}", problem);
  for (const auto& assignment : ctx.extra["--check"]) {
    const double dt = parse_dt(assignment);
    const auto problems = dem::check_timestep(report, dt, ctx.params.real("overlap_tolerance"));
    std::cout << fmt::format("check_dt: {:.6g}  # [s] {}\n", dt, problems.empty() ? "consistent" : "INCONSISTENT");
    if (problems.empty()) continue;
    std::string reasons;
    for (const auto& p : problems) reasons += "\n  - " + p;
    throw InputError("time step check failed:" + reasons);
  }
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
