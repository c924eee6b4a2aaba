#include "tidepile/avalanche/layout.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tidepile/core/constants.hpp"

namespace tidepile::avalanche {

using artifact::DType;

namespace {

double count(std::int64_t n) { return static_cast<double>(n); }

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// A value known only with a reference run; NaN without one (a campaign table then shows nan).
template <class F>
double with_reference(const Analysis& a, F value) {
  return a.against_reference ? value(a) : nan;
}

/// A value of the Eq. 8 check, known only with the pile's μ_s; NaN without it.
template <class F>
double with_safety(const Analysis& a, F value) {
  return a.safety ? value(*a.safety) : nan;
}

/// The slump's azimuth (LOC, from x toward y); NaN when no grain was displaced.
double slump_azimuth_rad(const Analysis& a) {
  return a.encounter.count() > 0 ? std::atan2(a.encounter.mean_shift_m.y(), a.encounter.mean_shift_m.x()) : nan;
}

/// The slump's azimuth less the planet's at perigee, in (-180, 180] deg; NaN unless both are known.
double slump_from_planet_deg(const Analysis& a) {
  if (!a.planet_azimuth_at_perigee_rad || a.encounter.count() == 0) return nan;
  const double d = std::remainder(slump_azimuth_rad(a) - *a.planet_azimuth_at_perigee_rad, 2 * pi);
  return (d == -pi ? pi : d) * deg_per_rad;
}

std::vector<artifact::DatasetSpec> summary_specs() {
  std::vector<artifact::DatasetSpec> specs;
  for (const auto& f : summary_fields()) {
    specs.push_back({"/summary/" + f.name, DType::f64, {}, f.unit, f.doc});
    specs.back().nan_means_unknown = true;  // values that need a reference run or the pile's mu_s
  }
  return specs;
}

}  // namespace

const std::vector<SummaryField>& summary_fields() {
  using A = const Analysis&;
  static const std::vector<SummaryField> fields{
      {"event_count", "1", "kinetic-energy events in the window", [](A a) { return count(std::ssize(a.events)); }},
      {"displaced_grains", "1", "free grains displaced beyond the threshold over the window",
       [](A a) { return count(a.encounter.count()); }},
      {"displaced_fraction", "1", "the same / the free grains",
       [](A a) { return a.free_grains > 0 ? count(a.encounter.count()) / count(a.free_grains) : 0.0; }},
      {"displaced_surface_grains", "1", "of them, at the surface at the window's start",
       [](A a) { return count(a.encounter.surface_count()); }},
      {"displaced_interior_grains", "1", "of them, in the interior",
       [](A a) { return count(a.encounter.count() - a.encounter.surface_count()); }},
      {"max_displacement", "m", "largest free-grain displacement over the window",
       [](A a) { return a.encounter.max_m; }},
      {"max_displacement_over_radius", "1", "the same in the grain's radii",
       [](A a) { return a.encounter.max_over_radius; }},
      {"displaced_grains_against_reference", "1",
       "free grains whose end positions with and without the planet (the reference run) lie beyond the threshold "
       "apart; NaN without a reference. The classification uses it when there is one",
       [](A a) { return with_reference(a, [](A r) { return count(r.against_reference->count()); }); }},
      {"max_displacement_against_reference_over_radius", "1", "the largest such distance, in the grain's radii",
       [](A a) { return with_reference(a, [](A r) { return r.against_reference->max_over_radius; }); }},
      {"slope_angle_change_against_reference_deg", "deg",
       "mean slope angle at the window's end less the reference's there (what the classification uses with a "
       "reference); NaN without one",
       [](A a) {
         return with_reference(
             a, [](A r) { return (r.after.slope_angle_rad - r.reference_after->slope_angle_rad) * deg_per_rad; });
       }},
      {"max_site_slope_change_deg", "deg",
       "largest |theta(t) - theta(window start)| of the effective gravity at the site over the window",
       [](A a) { return a.max_site_slope_change_rad * deg_per_rad; }},
      {"critical_slope_deg", "deg",
       "paper Eq. 8: theta_C = atan(mu_s) - theta_S (theta_S at the window's start); NaN without the sandpile input",
       [](A a) { return with_safety(a, [](const SafetyCheck& c) { return c.critical_slope_rad * deg_per_rad; }); }},
      {"eq8_margin_deg", "deg",
       "theta_C - the largest slope change: > 0 where Eq. 8 calls the pile safe; NaN without the sandpile input",
       [](A a) { return with_safety(a, [](const SafetyCheck& c) { return c.margin_rad() * deg_per_rad; }); }},
      {"slump_azimuth_deg", "deg",
       "azimuth of the displaced grains' mass-weighted mean displacement in the floor plane (LOC, from x toward y; "
       "paper 3.4's slump direction); NaN when none was displaced",
       [](A a) { return slump_azimuth_rad(a) * deg_per_rad; }},
      {"slump_shift", "m", "the length of that mean displacement in the floor plane",
       [](A a) { return a.encounter.mean_shift_m.norm(); }},
      {"planet_azimuth_at_perigee_deg", "deg",
       "azimuth of the planet's direction in the floor plane at perigee (LOC); NaN without the forcing input",
       [](A a) { return a.planet_azimuth_at_perigee_rad ? *a.planet_azimuth_at_perigee_rad * deg_per_rad : nan; }},
      {"slump_from_planet_deg", "deg",
       "slump azimuth less the planet's at perigee, in (-180, 180]: near 0 the pile slumped toward where the planet "
       "passed; NaN unless both are known",
       [](A a) { return slump_from_planet_deg(a); }},
      {"classification_code", "1", "0 none, 1 local slides, 2 avalanche (docs/avalanche.md)",
       [](A a) { return count(static_cast<std::int64_t>(a.outcome)); }},
      {"peak_kinetic_energy", "J", "largest total kinetic energy in the window", [](A a) { return a.peak_J; }},
      {"forcing_time_of_peak_kinetic_energy", "s", "its forcing time (from perigee)",
       [](A a) { return a.peak_forcing_time_s; }},
      {"planet_distance_at_peak_kinetic_energy", "m", "the planet's distance then",
       [](A a) { return a.peak_planet_distance_m; }},
      {"max_event_kinetic_energy", "J", "largest event peak (0: no events)",
       [](A a) {
         double peak_J = 0;
         for (const auto& e : a.events) peak_J = std::max(peak_J, e.samples.peak_J);
         return peak_J;
       }},
      {"baseline_kinetic_energy", "J",
       "the robust noise floor (median + k MAD); with a reference run events also clear its level at their time",
       [](A a) { return a.baseline_J; }},
      {"slope_angle_before_deg", "deg", "mean slope angle θ_S at the window's start",
       [](A a) { return a.before.slope_angle_rad * deg_per_rad; }},
      {"slope_angle_after_deg", "deg", "at its end", [](A a) { return a.after.slope_angle_rad * deg_per_rad; }},
      {"slope_angle_change_deg", "deg", "after - before",
       [](A a) { return (a.after.slope_angle_rad - a.before.slope_angle_rad) * deg_per_rad; }},
      {"outline_radius_before", "m", "outline radius (95th percentile of the grains' reach) at the start",
       [](A a) { return a.before.outline_radius_m; }},
      {"outline_radius_after", "m", "at the end", [](A a) { return a.after.outline_radius_m; }},
      {"height_before", "m", "pile height above the floor top at the start", [](A a) { return a.before.height_m; }},
      {"height_after", "m", "at the end", [](A a) { return a.after.height_m; }},
  };
  return fields;
}

const artifact::Layout& avalanche_layout() {
  static const artifact::Layout layout = [] {
    std::vector<artifact::DatasetSpec> d{
        {"/classification", DType::str, {}, "", "none, local_slides or avalanche (docs/avalanche.md)"},
        {"/detection/baseline_source",
         DType::str,
         {},
         "",
         "robust (median + k MAD) or reference (a no_flyby run), +noise_floor when the local run's noise floor "
         "raised it"},
        {"/detection/time", DType::f64, {-1}, "s", "simulation time of each energy sample of the window"},
        {"/detection/level",
         DType::f64,
         {-1},
         "J",
         "what the sample's events are measured against: the robust floor, or with a reference the higher of it "
         "and the reference's largest energy within reference_window"},
        {"/events/peak_time", DType::f64, {-1}, "s", "simulation time of each event's kinetic-energy peak"},
        {"/events/peak_forcing_time", DType::f64, {-1}, "s", "its forcing time (from perigee)"},
        {"/events/planet_distance", DType::f64, {-1}, "m", "planet - centre of mass at the peak"},
        {"/events/peak_kinetic_energy", DType::f64, {-1}, "J", "total kinetic energy at the peak"},
        {"/events/key_col_kinetic_energy", DType::f64, {-1}, "J", "the peak's key col (docs/avalanche.md)"},
        {"/events/start_time", DType::f64, {-1}, "s", "simulation time the event starts (energy at the level)"},
        {"/events/end_time", DType::f64, {-1}, "s", "simulation time it ends"},
        {"/events/snapshot_before", DType::i64, {-1}, "1", "index of the bracketing snapshot before (local.h5)"},
        {"/events/snapshot_after", DType::i64, {-1}, "1", "index of the bracketing snapshot after"},
        {"/events/displaced_grains", DType::i64, {-1}, "1", "grains displaced beyond the threshold between them"},
        {"/events/surface_grains", DType::i64, {-1}, "1", "of them, at the surface"},
        {"/events/max_displacement_over_radius", DType::f64, {-1}, "1", "largest free-grain displacement / radius"},
        {"/event_grains/event", DType::i64, {-1}, "1", "index of the event (row of /events)"},
        {"/encounter/snapshots", DType::i64, {2}, "1", "indices of the window's first and last snapshots (local.h5)"},
        {"/shape/axis", DType::f64, {2}, "m", "x, y of the pile axis at the window's start (the profiles' centre)"},
        {"/shape/profile_radius", DType::f64, {-1}, "m", "centre of each radial bin"},
        {"/shape/height_before", DType::f64, {-1}, "m", "h(r): highest grain top above the floor top, at the start"},
        {"/shape/height_after", DType::f64, {-1}, "m", "h(r) at the end"},
    };
    for (const std::string group : {"/event_grains", "/encounter"}) {
      d.push_back({group + "/grain_id", DType::i64, {-1}, "1", "stable id of each displaced grain (local.h5)"});
      d.push_back({group + "/displacement_over_radius", DType::f64, {-1}, "1", "its displacement / radius"});
      d.push_back({group + "/depth_over_radius", DType::f64, {-1}, "1", "depth of its top below the surface / radius"});
      d.push_back({group + "/at_surface", DType::u8, {-1}, "1", "1: at the surface (depth below surface_depth)"});
    }
    for (auto& s : summary_specs()) d.push_back(std::move(s));
    return artifact::with_rows(
        artifact::Layout{"tidepile.avalanche", 1,
                         "Avalanche analysis of a local run (paper §3.3-3.4, docs/avalanche.md): kinetic-energy "
                         "events, the grains each displaced, the whole encounter's displacements and the pile's "
                         "shape before and after. Times are those of local.h5.",
                         std::move(d)},
        {{"/detection/", "detection_samples"},
         {"/events/", "events"},
         {"/event_grains/", "event_grains"},
         {"/encounter/", "encounter_grains"},
         {"/shape/", "profile_bins"}});
  }();
  return layout;
}

std::string summary_csv(const Analysis& a) {
  std::string header, row;
  for (const auto& f : summary_fields()) {
    header += fmt::format("{}{} [{}]", header.empty() ? "" : ",", f.name, f.unit);
    row += fmt::format("{}{}", row.empty() ? "" : ",", f.value(a));
  }
  return header + "\n" + row + "\n";
}

}  // namespace tidepile::avalanche
