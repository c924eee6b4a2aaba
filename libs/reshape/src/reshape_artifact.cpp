#include "tidepile/reshape/reshape_artifact.hpp"

namespace tidepile::reshape {

using artifact::DType;

namespace {

artifact::DatasetSpec series(const std::string& path, long long columns, const std::string& unit,
                             const std::string& doc) {
  return {path, DType::f64, columns > 0 ? std::vector<long long>{-1, columns} : std::vector<long long>{-1}, unit, doc,
          true, true};
}

artifact::DatasetSpec scalar(const std::string& path, const std::string& unit, const std::string& doc) {
  artifact::DatasetSpec spec{path, DType::f64, {}, unit, doc};
  // a summary value a run cannot know (the rigid-body comparison of a reference run) is NaN
  spec.nan_means_unknown = path.rfind("/summary/", 0) == 0;
  return spec;
}

std::vector<artifact::DatasetSpec> series_group(const std::string& g, const std::string& time_doc) {
  return {series(g + "/time", 0, "s", time_doc),
          series(g + "/planet_distance", 0, "m", "planet - centre of mass (0 while isolated)"),
          series(g + "/shape_factor", 0, "1", "sigma = (I2 - I1)/(I3 - I1) of the boulders (paper Eq. 6)"),
          series(g + "/principal_moments", 3, "kg m^2", "I1 <= I2 <= I3 about the centre of mass"),
          series(g + "/omega", 3, "rad/s", "I^-1 L, simulation axes"),
          series(g + "/angular_momentum", 3, "kg m^2/s", "about the centre of mass, simulation axes"),
          series(g + "/kinetic_energy", 0, "J", "translational + rotational"),
          series(g + "/internal_kinetic_energy", 0, "J",
                 "kinetic energy relative to the pile's rigid motion (centre-of-mass velocity, omega = I^-1 L)"),
          series(g + "/energy_balance", 0, "J",
                 "kinetic + springs + dissipated - external work (self-gravity and tide): constant up to the "
                 "integration error"),
          series(g + "/max_overlap", 0, "1", "largest sphere overlap / smaller radius")};
}

}  // namespace

const artifact::Layout& reshape_layout() {
  static const artifact::Layout layout = [] {
    std::vector<artifact::DatasetSpec> d = {
        {"/boulders/radius", DType::f64, {-1}, "m", "sphere radii (body.h5 order)"},
        {"/boulders/mass", DType::f64, {-1}, "kg", "sphere masses (scaled to bulk_density when set)"},
        {"/encounter_start/position", DType::f64, {-1, 3}, "m", "centres at the encounter start, simulation axes"},
        {"/final/position", DType::f64, {-1, 3}, "m", "centres at the end, simulation axes"},
        {"/final/velocity", DType::f64, {-1, 3}, "m/s", "velocities at the end"},
        {"/contacts/material", DType::str, {}, "", "material (paper Table 1) whose friction and restitution are used"},
        scalar("/contacts/k_n", "kg/s^2", "normal spring constant chosen for the boulders"),
        scalar("/contacts/k_t", "kg/s^2", "tangential spring constant chosen for the boulders"),
        scalar("/contacts/stiffness_scale", "1", "k_n / k_n(material): the centimetre-grain constants scaled"),
        scalar("/contacts/overlap_target", "1", "static overlap aimed at (SRM12 eq. 5), fraction of a radius"),
        scalar("/contacts/overlap_spin_estimate", "1", "overlap of a hit at the equatorial spin speed (SRM12 eq. 4)"),
        scalar("/contacts/surface_gravity", "m/s^2", "G M / R_eq^2"),
        scalar("/contacts/contact_duration", "s", "t_c of two of the smallest spheres (SRM12 eq. 36-38)"),
        scalar("/contacts/dt", "s", "time step"),
        scalar("/preparation/sigma_body", "1", "sigma of body.h5 as built"),
        scalar("/preparation/sigma_settled", "1", "sigma after spin-up and settling"),
        {"/preparation/semi_axes_body", DType::f64, {3}, "m", "equivalent homogeneous-ellipsoid semi-axes, as built"},
        {"/preparation/semi_axes_settled", DType::f64, {3}, "m", "the same after settling"},
        scalar("/preparation/settle_time", "s", "simulated settling time"),
        scalar("/preparation/steady", "1", "1 when sigma became steady before settle_max"),
        scalar("/preparation/holds_shape", "1", "1 when the settled axis ratios are within shape_tolerance"),
        {"/preparation/message", DType::str, {}, "", "what happened in the preparation, in words"},
        scalar("/orbit/gm", "m^3/s^2", "planet GM"),
        scalar("/orbit/perigee_distance", "m", "perigee distance"),
        scalar("/orbit/perigee_speed", "m/s", "speed at perigee"),
        scalar("/orbit/eccentricity", "1", "of the Kepler orbit"),
        scalar("/orbit/start_time", "s", "orbit time at the encounter start (< 0)"),
        scalar("/orbit/end_time", "s", "orbit time at the encounter end"),
        {"/orbit/sim_to_spc", DType::f64, {3, 3}, "1", "rotation from simulation axes to SPC during the encounter"},
        scalar("/summary/bulk_density", "kg/m^3", "total mass / ellipsoid volume"),
        scalar("/summary/perigee_distance_planet_radii", "1", "perigee distance / planet radius"),
        scalar("/summary/roche_limit_planet_radii", "1", "fluid Roche limit 2.44 (rho_P/rho)^(1/3) (paper Table 2)"),
        scalar("/summary/boulders", "1", "number of spheres"),
        scalar("/summary/no_flyby", "1", "1: reference run in isolation (no tide) over the same window"),
        scalar("/summary/holds_shape", "1", "1: the settled pile kept the ellipsoid's axis ratios"),
        scalar("/summary/steady", "1", "1: sigma was steady before the encounter"),
        scalar("/summary/sigma_initial", "1", "sigma at the encounter start"),
        scalar("/summary/sigma_final", "1", "sigma at the encounter end"),
        scalar("/summary/delta_sigma_over_sigma", "1",
               "max |sigma(t) - sigma(start)| / sigma(start) over the encounter (paper Tables 2-3); NaN if skipped"),
        scalar("/summary/delta_sigma_over_sigma_final", "1", "|sigma(end) - sigma(start)| / sigma(start)"),
        scalar("/summary/sigma_noise", "1", "(max - min)/mean of sigma over the last settling checks: the noise floor"),
        scalar("/summary/spin_period_start", "h", "2 pi / |I^-1 L| at the encounter start"),
        scalar("/summary/spin_period_end", "h", "at the end"),
        scalar("/summary/spin_period_change_relative", "1", "(end - start) / start"),
        scalar("/summary/spin_axis_change", "deg", "angle between I^-1 L at the start and at the end"),
        scalar("/summary/rigid_spin_period_change_relative", "1",
               "the same for the settled pile frozen rigid and flown from the same start state (the torque's "
               "share; NaN for the reference run)"),
        scalar("/summary/perigee_attitude_offset", "deg",
               "angle between the trajectory's perigee attitude and the one the rigid companion reaches from the "
               "start orientation (0 up to the shooting residual: the start is found for the rigid body)"),
        scalar("/summary/max_relative_displacement_over_radius", "1",
               "largest boulder displacement relative to its neighbours (rigid motion removed) / its radius"),
        scalar("/summary/displaced_boulders", "1", "boulders moved by more than 0.1 radius relative to neighbours"),
        scalar("/summary/max_overlap", "1", "largest overlap / smaller radius, over all samples"),
        scalar("/summary/steps", "1", "time steps, settling and encounter"),
    };
    for (auto& s : series_group("/settle", "simulation time since the spin-up")) d.push_back(s);
    for (auto& s : series_group("/encounter", "orbit time, 0 at perigee")) d.push_back(s);
    return artifact::with_rows(
        artifact::Layout{
            "tidepile.reshape", 1,
            "The flexible rubble pile through the encounter (paper §3.1, Tables 2-3): the boulders of body.h5 with "
            "self-gravity and soft-sphere contacts, spun up and settled in isolation, then flown past the planet along "
            "the flyby's Kepler orbit in the centre-of-mass frame (axes fixed in inertial space) with the tidal term. "
            "Shape factor, spin state and energy/angular-momentum ledgers over time (docs/reshape.md).",
            d},
        {{"/boulders/", "boulders"},
         {"/encounter_start/", "boulders"},
         {"/final/", "boulders"},
         {"/settle/", "settle_samples"},
         {"/encounter/", "encounter_samples"}});
  }();
  return layout;
}

}  // namespace tidepile::reshape
