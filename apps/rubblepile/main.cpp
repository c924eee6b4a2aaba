// tidepile-rubblepile: the rigid rubble-pile model of the asteroid (paper §2.2 Fig. 4, §3.1 Fig. 5)
// as body.h5: spheres in the principal-axis body frame, mass properties, attitude markers.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "tidepile/artifact/writer.hpp"
#include "tidepile/artifact/xdmf.hpp"
#include "tidepile/body/ellipsoid.hpp"
#include "tidepile/body/layouts.hpp"
#include "tidepile/body/mass_properties.hpp"
#include "tidepile/body/packing.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/default_scene.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/frames/site_forcing.hpp"

using namespace tidepile;

namespace {

cli::StageSpec make_spec() {
  namespace scene = default_scene;
  cli::ParamTable t;
  t.choice("model", "lattice", {"lattice", "bimodal", "ellipsoid"},
           "equal spheres close packed (paper Fig. 4), a random bimodal packing (paper Fig. 5), or the "
           "homogeneous ellipsoid itself (no spheres: exact moments and field)")
      .choice("lattice", "fcc", {"fcc", "hcp"}, "close-packed lattice of the 'lattice' model")
      .choice("placement", "symmetric", {"symmetric", "searched"},
              "'lattice': fcc mirror-symmetric about the principal planes (level poles, docs/flyby.md), or the "
              "lattice offset searched for the count (the poles tilt by up to 4.4 deg)")
      .integer("sphere_count", "1", scene::lattice_sphere_count,
               "target number of equal spheres ('lattice'); the radius (and, if searched, the offset) is searched "
               "to reach it",
               cli::at_least(1))
      .real("big_radius", "m", scene::bimodal_big_radius_m, "radius of the big spheres ('bimodal')", cli::positive())
      .integer("big_count", "1", scene::bimodal_big_count, "number of big spheres ('bimodal')", cli::non_negative())
      .real("small_radius", "m", scene::bimodal_small_radius_m, "radius of the small spheres ('bimodal')",
            cli::positive())
      .integer("small_count", "1", scene::bimodal_small_count, "number of small spheres ('bimodal')",
               cli::non_negative())
      .integer("seed", "1", 1, "seed of the random packing ('bimodal')", cli::non_negative())
      .real_list("shape_ratios", "1", {scene::shape_ratio_x, scene::shape_ratio_y, scene::shape_ratio_z},
                 "axis ratios a:b:c of the bounding ellipsoid, a >= b >= c", cli::positive())
      .real("equivalent_radius", "m", scene::equivalent_radius_m, "radius of the sphere of the ellipsoid's volume",
            cli::positive())
      .choice("mass_source", "mass", {"mass", "density"},
              "total mass from 'mass', or from 'bulk_density' x ellipsoid volume (recorded)")
      .real("mass", "kg", scene::body_mass_kg, "total mass (mass_source=mass)", cli::positive())
      .real("bulk_density", "kg/m^3", scene::bulk_density_kg_m3, "bulk density (mass_source=density)", cli::positive());
  return {"rubblepile",
          "Rigid rubble-pile model of the asteroid: spheres in an ellipsoid, mass properties, markers",
          "Fills a tri-axial ellipsoid with equal spheres on a close-packed lattice (radius and lattice offset "
          "chosen to reach the target count) or with a seeded random non-overlapping bimodal packing (sphere "
          "centres inside the ellipsoid), computes the centre of mass, the inertia tensor (spheres' own moments "
          "included), principal moments and axes, rotates the model into its principal-axis frame (x long, z "
          "short), the shape factor sigma = (I2-I1)/(I3-I1), and picks three surface spheres as attitude markers.",
          std::move(t),
          {},
          &body::body_layout(),
          "body.h5",
          {}};
}

body::Ellipsoid shape_from(const cli::Params& p) {
  const auto& r = p.real_list("shape_ratios");
  if (r.size() != 3 || r[0] < r[1] || r[1] < r[2])
    throw InputError(InputProblem{"parameters", "shape_ratios", cli::value_text(r), "three ratios a >= b >= c > 0"});
  return body::Ellipsoid::from_ratios(Vec3(r[0], r[1], r[2]), p.real("equivalent_radius"));
}

struct Packing {
  body::SphereSet spheres;
  std::string description;
  long long target = 0;
  double smallest_gap_m = 0;
};

Packing pack(const cli::Params& p, const body::Ellipsoid& shape) {
  if (p.text("model") == "ellipsoid")
    return {body::SphereSet{MatN3(0, 3), VecX(0)}, "homogeneous ellipsoid, no spheres", 0, 0.0};
  if (p.text("model") == "lattice") {
    const auto lattice = body::lattice_from_name(p.text("lattice"));
    const auto placement = body::placement_from_name(p.text("placement"));
    auto fill = body::lattice_fill_to_count(shape, lattice, p.integer("sphere_count"), placement);
    const std::string text = fmt::format(
        "{} lattice, {} placement, sphere radius {:.6f} m, offset ({}, {}, {}) of the cell, centres inside the "
        "ellipsoid",
        body::to_string(lattice), body::to_string(placement), fill.radius_m, fill.offset.x(), fill.offset.y(),
        fill.offset.z());
    return {std::move(fill.spheres), text, p.integer("sphere_count"), 0.0};
  }
  const std::vector<body::SphereSpecies> species{{p.real("big_radius"), p.integer("big_count")},
                                                 {p.real("small_radius"), p.integer("small_count")}};
  if (species[0].count + species[1].count < 4)
    throw InputError(InputProblem{"parameters", "big_count + small_count",
                                  std::to_string(species[0].count + species[1].count), "at least 4 spheres"});
  body::RandomPackingReport report;
  auto spheres = body::random_packing(shape, species, static_cast<std::uint64_t>(p.integer("seed")), &report);
  const std::string text = fmt::format(
      "random bimodal packing, seed {}, {} relaxation passes, centres inside the ellipsoid, smallest gap {:.3e} m",
      p.integer("seed"), report.relaxation_passes, report.smallest_gap_m);
  return {std::move(spheres), text, species[0].count + species[1].count, report.smallest_gap_m};
}

/// θ of F_A alone at the six poles, for the model's own field and the homogeneous ellipsoid's.
struct PoleSlopes {
  Eigen::Matrix<double, 6, 1> own, ellipsoid;
};

PoleSlopes pole_slopes(const body::RigidModel& m, const body::Ellipsoid& shape) {
  frames::SelfGravityModels g;
  g.centres_m = m.spheres.centre_m;
  g.radii_m = m.spheres.radius_m;
  g.masses_kg = m.masses_kg;
  const Vec3& axes = shape.semi_axes_m;
  g.ellipsoid = {axes.x(), axes.y(), axes.z(), m.inertial.mass_kg / shape.volume_m3()};
  g.shape = {axes, m.construction.centre_of_mass_m, m.construction.principal_axes};
  const auto field = [&](frames::SelfGravityModel model) {
    return frames::pole_slopes_rad(g.shape, [&](const frames::Site& s) { return g.at(s, model); });
  };
  return {field(frames::SelfGravityModel::body), field(frames::SelfGravityModel::ellipsoid)};
}

void run(cli::StageContext& ctx) {
  const cli::Params& p = ctx.params;
  const body::Ellipsoid shape = shape_from(p);
  Packing packing = pack(p, shape);
  const bool by_density = p.text("mass_source") == "density";
  const double mass_kg = by_density ? p.real("bulk_density") * shape.volume_m3() : p.real("mass");
  const body::RigidModel model = body::rigid_model(packing.spheres, shape, mass_kg);
  const body::SphereSet& spheres = model.spheres;
  const body::MassProperties& construction = model.construction;
  const body::MassProperties& inertial = model.inertial;
  const double sigma = body::shape_factor(inertial.principal_moments_kg_m2);
  const Vec3 homogeneous = body::homogeneous_principal_moments(shape, mass_kg);
  const double sigma_h = body::shape_factor(homogeneous);
  const PoleSlopes slopes = pole_slopes(model, shape);
  spdlog::info(
      "{}: {} spheres ({}), sigma = {:.4f} (homogeneous ellipsoid {:.4f}); pole slopes of F_A {:.3f}, "
      "{:.3f}, {:.3f} deg at p_x, p_y, p_z",
      ctx.spec.executable(), spheres.size(), packing.description, sigma, sigma_h, slopes.own(0) * deg_per_rad,
      slopes.own(1) * deg_per_rad, slopes.own(2) * deg_per_rad);

  artifact::Writer w(ctx.output, body::body_layout());
  w.write("/spheres/position", spheres.centre_m);
  w.write("/spheres/radius", spheres.radius_m);
  w.write("/spheres/mass", model.masses_kg);
  w.write_string("/model/kind", p.text("model"));
  w.write_string("/model/description", packing.description);
  w.write_scalar("/model/target_count", static_cast<double>(packing.target));
  w.write_scalar("/model/count", static_cast<double>(spheres.size()));
  w.write("/shape/semi_axes", shape.semi_axes_m);
  w.write_scalar("/shape/volume", shape.volume_m3());
  w.write_scalar("/mass_properties/mass", mass_kg);
  w.write_string("/mass_properties/mass_source", by_density ? "density" : "mass");
  w.write_scalar("/mass_properties/bulk_density", mass_kg / shape.volume_m3());
  w.write("/mass_properties/inertia_tensor", inertial.inertia_kg_m2);
  w.write("/mass_properties/principal_moments", inertial.principal_moments_kg_m2);
  w.write_scalar("/mass_properties/shape_factor", sigma);
  w.write("/mass_properties/construction_centre_of_mass", construction.centre_of_mass_m);
  w.write("/mass_properties/construction_principal_axes", construction.principal_axes);
  w.write("/homogeneous_ellipsoid/principal_moments", homogeneous);
  w.write_scalar("/homogeneous_ellipsoid/shape_factor", sigma_h);
  w.write("/markers/index", Eigen::Matrix<std::int64_t, 3, 1>(model.marker_index.cast<std::int64_t>()));
  w.write("/markers/position", model.marker_position_m);
  w.write_strings("/poles/names", {frames::six_poles.begin(), frames::six_poles.end()});
  w.write("/poles/slope", slopes.own);
  w.write("/poles/slope_homogeneous_ellipsoid", slopes.ellipsoid);

  const Mat3& I = inertial.inertia_kg_m2;
  const double off_diagonal = (I - Mat3(I.diagonal().asDiagonal())).norm() / I.diagonal().norm();
  const double count_miss =
      packing.target > 0 ? std::abs(static_cast<double>(spheres.size() - packing.target)) / packing.target : 0.0;
  w.commit(ctx.provenance({
      {"count_miss_relative", count_miss, "1", "|count obtained - target| / target"},
      {"inertia_off_diagonal_relative", off_diagonal, "1",
       "off-diagonal part of the BDY inertia tensor / its diagonal (principal-axis rotation residual)"},
      {"shape_factor_vs_homogeneous", sigma - sigma_h, "1", "sigma of the model - sigma of the homogeneous ellipsoid"},
      {"smallest_gap", packing.smallest_gap_m, "m", "min |c_i - c_j| - r_i - r_j (bimodal; 0 for the lattice)"},
      {"pole_slope_max", slopes.own.cwiseAbs().maxCoeff(), "rad",
       "largest theta of the model's own gravity at the six poles (0 for a model symmetric about its principal "
       "planes)"},
  }));
  if (spheres.size() > 0)
    artifact::write_xdmf(std::filesystem::path(ctx.output).replace_extension(".xdmf"), ctx.output, spheres.size(),
                         {{0.0, "/spheres/position", {{"radius", "/spheres/radius", 1, artifact::DType::f64}}}});
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
