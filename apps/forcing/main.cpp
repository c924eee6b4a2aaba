// tidepile-forcing: what a surface site feels through a flyby (paper §2.2 Eq. 5–8, §3.2):
// local-frame forcing at sites, slope-angle changes, a surface map and the summary.
#include <spdlog/spdlog.h>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/body/layouts.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/frames/forcing_artifact.hpp"
#include "tidepile/frames/interpolation.hpp"
#include "tidepile/frames/site_forcing.hpp"
#include "tidepile/frames/surface_map.hpp"

using namespace tidepile;
using namespace tidepile::frames;

namespace {

cli::StageSpec make_spec() {
  cli::ParamTable t;
  t.text("sites", "p_x,p_y,p_z",
         "comma-separated sites: p_x, p_y, p_z, -p_x, -p_y, -p_z, lat:LAT:lon:LON (degrees), dir:X:Y:Z (BDY)")
      .choice("self_gravity", "body", {"body", "spheres", "ellipsoid"},
              "F_A in F_E: the body model's own (its spheres, or the ellipsoid model's exact field), summed over "
              "the model's spheres, or the homogeneous ellipsoid's closed form")
      .real("level_tolerance", "deg", 0.5,
            "warn when a site in 'sites' starts steeper than this (the paper's sites are level, section 3.2)",
            cli::non_negative())
      .integer("map_longitudes", "1", 90, "surface-map cells in longitude", cli::at_least(4))
      .integer("map_latitudes", "1", 45, "surface-map cells in latitude", cli::at_least(2))
      .real("strong_fraction", "1", 0.9, "strong perturbation: |tidal| above this fraction of its peak",
            {0.0, 1.0, true, true});
  return {"forcing",
          "Local-frame forcing at surface sites, slope-angle changes and surface maps from a rigid flyby",
          "Reads the body model and its flyby and writes, for each site, every term of the effective gravity F_E "
          "(paper Eq. 7) in the site's LOC frame at each recorded instant, the slope angle theta, deflection alpha "
          "and slope change, plus what the local simulation needs for the full equation (paper Eq. 5); a "
          "longitude x latitude map of the slope change; and the largest changes over the surface and at the poles.",
          std::move(t),
          {{"flyby", "tidepile.flyby", "the rigid flyby (tidepile-flyby)"},
           {"body", "tidepile.body", "the body model the flyby used (tidepile-rubblepile)"}},
          &forcing_layout(),
          "forcing.h5",
          {}};
}

struct Inputs {
  BodyMotion motion;
  SelfGravityModels models;
};

Inputs read_inputs(const cli::StageContext& ctx) {
  const artifact::Reader flyby(ctx.input("flyby"), body::flyby_layout());
  const artifact::Reader body(ctx.input("body"), body::body_layout());
  Inputs in;
  in.motion = body_motion(flyby.scalar("/orbit/gm"), flyby.scalar("/perigee/time"), flyby.vector("/time"),
                          flyby.matrix("/attitude/quaternion"), flyby.matrix("/centre/position"),
                          flyby.matrix("/centre/acceleration"), flyby.matrix("/planet/position"),
                          flyby.matrix("/attitude/angular_velocity"), flyby.matrix("/attitude/angular_acceleration"));
  const Vec3 axes = body.vector("/shape/semi_axes");
  in.models.centres_m = body.matrix("/spheres/position");
  in.models.radii_m = body.vector("/spheres/radius");
  in.models.masses_kg = body.vector("/spheres/mass");
  in.models.ellipsoid = {axes.x(), axes.y(), axes.z(), body.scalar("/mass_properties/bulk_density")};
  in.models.shape = {axes, body.vector("/mass_properties/construction_centre_of_mass"),
                     body.matrix("/mass_properties/construction_principal_axes")};
  return in;
}

void write_site(artifact::Writer& w, const std::string& group, const Site& site, const SiteForcing& f,
                const BodyMotion& motion) {
  const std::string g = group + "/";
  w.write_string(g + "name", site.name);
  w.write(g + "position_bdy", site.frame.origin_bdy);
  w.write(g + "position_loc", site.frame.to_loc(site.frame.origin_bdy));
  w.write(g + "loc_to_bdy", site.frame.loc_to_bdy);
  w.write(g + "self_gravity", f.self_gravity);
  w.write(g + "self_gravity_spheres", f.self_gravity_spheres);
  w.write(g + "self_gravity_ellipsoid", f.self_gravity_ellipsoid);
  w.write(g + "self_gravity_gradient", f.self_gravity_gradient);
  w.write(g + "tidal", f.tidal);
  w.write(g + "centrifugal", f.centrifugal);
  w.write(g + "ltif", f.ltif);
  w.write(g + "effective_gravity", f.effective);
  w.write(g + "omega", f.omega);
  w.write(g + "omega_dot", f.omega_dot);
  w.write(g + "planet_position", f.planet);
  w.write(g + "com_acceleration", f.com_acceleration);
  w.write(g + "magnitude", f.magnitude);
  w.write(g + "slope", f.slope);
  w.write(g + "deflection", f.deflection);
  w.write(g + "delta_slope", f.delta_slope);
  w.write(g + "tidal_magnitude", f.tidal_magnitude);
  w.write_scalar(g + "max_abs_delta_slope", std::abs(f.delta_slope(f.max_index)));
  w.write_scalar(g + "time_of_max", motion.time_s(f.max_index) - motion.perigee_time_s);
  w.write_scalar(g + "strong_duration", f.strong_duration_s);
}

void write_map(artifact::Writer& w, const SurfaceMap& map) {
  w.write("/map/longitude", map.longitude_rad);
  w.write("/map/latitude", map.latitude_rad);
  w.write("/map/delta_slope_perigee", map.delta_slope_perigee_rad);
  w.write("/map/max_abs_delta_slope", map.max_abs_delta_slope_rad);
  w.write("/map/time_of_max", map.time_of_max_s);
  w.write("/map/start_slope", map.start_slope_rad);
  Eigen::Index j = 0, i = 0;
  const double largest = map.max_abs_delta_slope_rad.maxCoeff(&j, &i);
  w.write_scalar("/summary/max_abs_delta_slope", largest);
  w.write_scalar("/summary/latitude_of_max", map.latitude_rad(j));
  w.write_scalar("/summary/longitude_of_max", map.longitude_rad(i));
  w.write_scalar("/summary/time_of_max", map.time_of_max_s(j, i));
  spdlog::info("largest |dtheta| over the surface: {:.4f} deg at lat {:.1f}, lon {:.1f} deg, {:.1f} min from perigee",
               largest * deg_per_rad, map.latitude_rad(j) * deg_per_rad, map.longitude_rad(i) * deg_per_rad,
               map.time_of_max_s(j, i) / 60.0);
}

/// θ at the start of the record at the six poles, and a warning for each site that starts steeper
/// than the tolerance: the paper chose its sites "since the effective gravity slope angle is near
/// zero at these locations" (§3.2).
void write_start_slopes(artifact::Writer& w, const std::vector<std::pair<std::string, double>>& site_slopes,
                        const Eigen::Matrix<double, 6, 1>& poles, double tolerance_rad) {
  w.write("/start_slope/poles", poles);
  w.write_strings("/start_slope/names", {six_poles.begin(), six_poles.end()});
  w.write_scalar("/start_slope/level_tolerance", tolerance_rad);
  for (const auto& [name, slope] : site_slopes)
    if (slope > tolerance_rad)
      spdlog::warn(
          "site {} starts on a slope of {:.3f} deg, steeper than level_tolerance = {:.3f} deg: the paper's "
          "test sites are level (section 3.2); the body model's gravity tilts it (docs/forcing.md)",
          name, slope * deg_per_rad, tolerance_rad * deg_per_rad);
}

void run(cli::StageContext& ctx) {
  const Inputs in = read_inputs(ctx);
  const auto& p = ctx.params;
  const SelfGravityModel asked = self_gravity_model_from_name(p.text("self_gravity"));
  if (asked == SelfGravityModel::spheres && !in.models.has_spheres())
    throw InputError(InputProblem{ctx.input("body").string(), "self_gravity", "spheres",
                                  "body or ellipsoid: this body model is the homogeneous ellipsoid (no spheres)"});
  const SelfGravityModel model = in.models.resolved(asked);
  const auto self_gravity = [&](const Site& s) { return in.models.at(s, model); };
  std::vector<Site> sites;
  try {
    sites = parse_sites(p.text("sites"), in.models.shape);
  } catch (const InputError& e) {
    throw InputError(std::string("parameters: ") + e.what());
  }
  artifact::Writer w(ctx.output, forcing_layout());
  const BodyMotion& motion = in.motion;
  VecX distance(motion.samples());
  for (Eigen::Index k = 0; k < motion.samples(); ++k) distance(k) = motion.planet.row(k).norm();
  w.write("/time", motion.time_s);
  w.write("/time_from_perigee", (motion.time_s.array() - motion.perigee_time_s).matrix());
  w.write("/planet_distance", distance);
  w.write_scalar("/gm", motion.gm_m3_s2);
  w.write_scalar("/perigee_time", motion.perigee_time_s);
  w.write_string("/site_list", p.text("sites"));
  w.write_string("/self_gravity_model", model == SelfGravityModel::spheres ? "spheres" : "ellipsoid");
  double gravity_difference = 0, interpolation_error = 0, slope_interpolation_error = 0;
  std::vector<std::pair<std::string, double>> site_slopes;
  for (const Site& site : sites) {
    const SiteForcing f = site_forcing(motion, site, self_gravity(site), in.models, p.real("strong_fraction"));
    write_site(w, "/sites/" + site.key, site, f, motion);
    site_slopes.emplace_back(site.name, f.slope(0));
    gravity_difference = std::max(gravity_difference, (f.self_gravity_spheres - f.self_gravity_ellipsoid).norm() /
                                                          f.self_gravity_ellipsoid.norm());
    const double miss = interpolation_error_estimate(motion.time_s, f.effective);
    interpolation_error = std::max(interpolation_error, miss);
    slope_interpolation_error = std::max(slope_interpolation_error, miss / f.magnitude.minCoeff());
  }
  for (const char* pole : {"p_x", "p_y", "p_z"}) {
    const Site site = parse_sites(pole, in.models.shape).front();
    const SiteForcing f = site_forcing(motion, site, self_gravity(site), in.models, p.real("strong_fraction"));
    const std::string g = std::string("/summary/") + pole + "/";
    w.write(std::string("/poles/") + pole + "/delta_slope", f.delta_slope);
    w.write_scalar(g + "max_abs_delta_slope", std::abs(f.delta_slope(f.max_index)));
    w.write_scalar(g + "time_of_max", motion.time_s(f.max_index) - motion.perigee_time_s);
    w.write_scalar(g + "strong_duration", f.strong_duration_s);
    spdlog::info("{}: max |dtheta| {:.4f} deg, {:.1f} min from perigee; strong for {:.1f} min", pole,
                 std::abs(f.delta_slope(f.max_index)) * deg_per_rad,
                 (motion.time_s(f.max_index) - motion.perigee_time_s) / 60.0, f.strong_duration_s / 60.0);
  }
  const Eigen::Matrix<double, 6, 1> pole_slopes = pole_slopes_rad(in.models.shape, [&](const Site& s) {
    return forcing_at(motion.gm_m3_s2, motion.at(0), s.frame.origin_bdy, self_gravity(s)).total();
  });
  write_start_slopes(w, site_slopes, pole_slopes, p.real("level_tolerance") * rad_per_deg);
  write_map(w, surface_map(motion, in.models, model, static_cast<int>(p.integer("map_longitudes")),
                           static_cast<int>(p.integer("map_latitudes"))));
  w.commit(ctx.provenance(
      {{"self_gravity_model_difference", gravity_difference, "1",
        "max over sites of |F_A(spheres) - F_A(ellipsoid)| / |F_A(ellipsoid)|"},
       {"interpolation_error_effective_gravity", interpolation_error, "m/s^2",
        "cubic interpolation error of F_E at the recorded cadence (odd samples from even, scaled by 2^-3)"},
       {"interpolation_error_slope", slope_interpolation_error, "rad", "the same divided by the smallest F"}}));
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
