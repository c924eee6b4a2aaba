// tidepile-avalanche: what the encounter did to the pile of a local run (paper §3.3-3.4) — events
// from the kinetic energy, the grains they displaced, and the pile's shape before and after.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/avalanche/analysis.hpp"
#include "tidepile/avalanche/layout.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/constants.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/text_file.hpp"
#include "tidepile/frames/forcing_artifact.hpp"
#include "tidepile/granular/layout.hpp"
#include "tidepile/local/local_artifact.hpp"

using namespace tidepile;
namespace fs = std::filesystem;

namespace {

cli::StageSpec make_spec() {
  cli::ParamTable t;
  t.choice("kinetic_energy", "total", {"total", "translational"},
           "series the events are found in: total (paper Figs. 12-14) or translational (leaves out free spins)")
      .real("displacement_threshold", "grain_radius", 0.1,
            "a grain is displaced when it moved more than this (paper Fig. 12: 0.1 of a radius)", cli::positive())
      .real("surface_depth", "grain_radius", 1.0,
            "a displaced grain is at the surface when its top lies less than this below the surface above it",
            cli::positive())
      .real("mad_factor", "1", 5.0, "k of the robust noise floor median + k * 1.4826 * MAD of the kinetic energy",
            cli::non_negative())
      .real("relative_prominence", "1", 1.0,
            "an event's peak exceeds (1 + this) x max(its key col, the baseline) (docs/avalanche.md)", cli::positive())
      // The paper's unaffected gravel pile "remains very small (~10^-14 J)" (§3.3, Fig. 12a): a locked
      // pile rings at that level under the changing tide, so the default floor stands 10x above it.
      .real("energy_floor", "J", 1e-13,
            "the baseline is at least this: 10x the paper's ~1e-14 J of a pile the encounter leaves unaffected "
            "(paper 3.3), under which a locked pile rings as the tide changes (docs/avalanche.md); 0: none",
            cli::non_negative())
      .real("noise_floor_factor", "1", 1.0,
            "after a quiet start (local's quiet_damping > 0), the baseline is at least this x the largest kinetic "
            "energy of the local run's hold, the pile's noise floor (/summary/hold_max_kinetic_energy); 0: not used",
            cli::non_negative())
      .real("reference_window", "s", 60.0,
            "with a reference run: its level at t is its largest kinetic energy within this of t", cli::non_negative())
      .real_list("slope_fit_band", "1", {0.2, 0.8},
                 "surface grains in this height band (fraction of the pile height) fit the cone of theta_S",
                 cli::closed(0.0, 1.0))
      .real("profile_bin_width", "grain_radius", 4.0, "radial bin width of h(r), in mean free-grain radii",
            cli::positive())
      .integer("slide_min_grains", "1", 1, "local slides: at least this many grains displaced over the window",
               cli::at_least(1))
      .real("avalanche_fraction", "1", 0.05, "avalanche: at least this fraction of the free grains displaced ...",
            {0.0, 1.0, true, false})
      .real("avalanche_slope_change", "deg", 2.0, "... or the mean slope angle changed by at least this (0: off)",
            cli::non_negative());
  return {
      "avalanche",
      "Avalanche analysis of a local run: events, displaced grains, shape change",
      "Finds the events of a local run as peaks of its kinetic energy above the noise floor (robust, or "
      "the level of a no_flyby reference run), the grains each event displaced between the snapshots that "
      "bracket it (surface or interior), the grains the whole window displaced, the pile's height profile, "
      "slope and outline before and after, and classifies the outcome as none, local slides or avalanche "
      "(docs/avalanche.md). Writes avalanche.h5 and a one-row CSV of its summary next to it (<out stem>.csv).",
      std::move(t),
      {{"local", "tidepile.local", "the local run (tidepile-local)"},
       {"reference", "tidepile.local", "a reference run of the same pile written with no_flyby", false},
       {"sandpile", "tidepile.sandpile",
        "the pile the local run started from (its input of that name): its mu_s for the paper's Eq. 8 check", false},
       {"forcing", "tidepile.forcing",
        "the forcing the local run read (its input of that name): the planet's direction at perigee, against which "
        "the slump's direction is given (paper 3.4)",
        false}},
      &avalanche::avalanche_layout(),
      "avalanche.h5",
      {}};
}

avalanche::Settings settings_from(const cli::Params& p) {
  const auto& band = p.real_list("slope_fit_band");
  if (band.size() != 2 || band[0] >= band[1])
    throw InputError(InputProblem{"parameters", "slope_fit_band", cli::value_text(band), "[low, high], low < high"});
  avalanche::Settings s;
  s.mad_factor = p.real("mad_factor");
  s.reference_window_s = p.real("reference_window");
  s.noise_floor_factor = p.real("noise_floor_factor");
  s.events = {p.real("relative_prominence"), p.real("energy_floor")};
  s.motion = {p.real("displacement_threshold"), p.real("surface_depth")};
  s.slope_fit_band = {band[0], band[1]};
  s.profile_bin_width_over_radius = p.real("profile_bin_width");
  s.classification = {p.integer("slide_min_grains"), p.real("avalanche_fraction"),
                      p.real("avalanche_slope_change") * rad_per_deg};
  return s;
}

avalanche::Snapshots read_snapshots(const artifact::Reader& r, Eigen::Index grains) {
  const auto times = r.matrix("/snapshot_times");
  const auto names = r.has("/snapshots") ? r.members("/snapshots") : std::vector<std::string>{};
  if (static_cast<Eigen::Index>(names.size()) != times.rows())
    throw InputError(InputProblem{r.path().string(), "/snapshots", fmt::format("{} snapshots", names.size()),
                                  fmt::format("one per row of /snapshot_times ({})", times.rows())});
  avalanche::Snapshots s{times.col(0), times.col(1), {}};
  for (const auto& name : names) {
    s.position_m.push_back(r.matrix("/snapshots/" + name + "/position"));
    if (s.position_m.back().rows() != grains || !s.position_m.back().allFinite())
      throw InputError(InputProblem{r.path().string(), "/snapshots/" + name + "/position",
                                    fmt::format("{} rows{}", s.position_m.back().rows(),
                                                s.position_m.back().allFinite() ? "" : ", not all finite"),
                                    fmt::format("one finite row per grain of /grains ({})", grains)});
  }
  return s;
}

/// A 1-D series of local.h5, checked to be finite and as long as /series/time.
VecX read_series(const artifact::Reader& r, const std::string& path, Eigen::Index samples) {
  const VecX values = r.vector(path);
  if (values.size() != samples || !values.allFinite())
    throw InputError(InputProblem{r.path().string(), path,
                                  fmt::format("{} values, finite: {}", values.size(), values.allFinite()),
                                  fmt::format("{} finite values (one per /series/time)", samples)});
  return values;
}

/// `with_rotation`: the kinetic energy is translational + rotational, else translational only.
avalanche::LocalRun read_local(const fs::path& path, bool with_rotation) {
  const artifact::Reader r(path, local::local_layout());
  avalanche::LocalRun run;
  run.grains = {r.vector("/grains/radius"), r.vector("/grains/mass"), r.vector<std::uint8_t>("/grains/fixed"),
                r.vector<std::int64_t>("/grains/id")};
  const VecX time_s = r.vector("/series/time");
  const auto n = time_s.size();
  VecX kinetic_J = read_series(r, "/series/kinetic_translational", n);
  if (with_rotation) kinetic_J += read_series(r, "/series/kinetic_rotational", n);
  run.series = {read_series(r, "/series/time", n), read_series(r, "/series/forcing_time", n), kinetic_J,
                read_series(r, "/series/planet_distance", n),
                r.has("/series/slope_angle") ? read_series(r, "/series/slope_angle", n) : VecX()};
  run.window_start_s = r.scalar("/window/hold") - 0.5 * r.scalar("/window/dt");
  if (r.scalar("/window/quiet_start_time") > 0) run.noise_floor_J = r.scalar("/summary/hold_max_kinetic_energy");
  run.snapshots = read_snapshots(r, run.grains.size());
  return run;
}

/// The reference's level at each of the run's window samples and its end state, after checking it
/// is a no_flyby run of the same pile that ends when the run does.
avalanche::Reference read_reference(const fs::path& path, const avalanche::LocalRun& run, bool with_rotation,
                                    double half_width_s) {
  const std::string mode = artifact::Reader(path, local::local_layout()).string("/window/mode");
  if (mode != "no_flyby")
    throw InputError(InputProblem{path.string(), "/window/mode", "'" + mode + "'", "'no_flyby' (a reference run)"});
  const avalanche::LocalRun reference = read_local(path, with_rotation);
  if (reference.grains.size() != run.grains.size() || reference.grains.radius_m != run.grains.radius_m)
    throw InputError(InputProblem{path.string(), "/grains/radius", "other grains than the local run's",
                                  "a reference run of the same pile"});
  const double end_s = run.snapshots.time_s(run.snapshots.time_s.size() - 1);
  const double reference_end_s = reference.snapshots.time_s(reference.snapshots.time_s.size() - 1);
  if (std::abs(reference_end_s - end_s) > 1e-9 * std::max(1.0, std::abs(end_s)))
    throw InputError(InputProblem{path.string(), "/snapshot_times", fmt::format("last at {} s", reference_end_s),
                                  fmt::format("the local run's last, at {} s (the same duration)", end_s)});
  return {avalanche::reference_level_J(run, reference, half_width_s, path.string()),
          reference.snapshots.position_m.back()};
}

/// One value per row of `rows`, as a column of type T.
template <class T, class Row, class F>
Eigen::Matrix<T, Eigen::Dynamic, 1> column(const std::vector<Row>& rows, F value) {
  Eigen::Matrix<T, Eigen::Dynamic, 1> c(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) c(static_cast<Eigen::Index>(k)) = static_cast<T>(value(rows[k]));
  return c;
}

using Moved = avalanche::DisplacedGrain;
using EventRow = avalanche::EventReport;

void write_grains(artifact::Writer& w, const std::string& group, const std::vector<Moved>& moved,
                  const avalanche::Grains& grains) {
  w.write(group + "/grain_id", column<std::int64_t>(moved, [&](const Moved& g) { return grains.id(g.index); }));
  w.write(group + "/displacement_over_radius", column<double>(moved, [](const Moved& g) { return g.over_radius; }));
  w.write(group + "/depth_over_radius", column<double>(moved, [](const Moved& g) { return g.depth_over_radius; }));
  w.write(group + "/at_surface", column<std::uint8_t>(moved, [](const Moved& g) { return g.at_surface; }));
}

/// Every event's displaced grains in one list, with the event each belongs to.
void write_event_grains(artifact::Writer& w, const std::vector<EventRow>& events, const avalanche::Grains& grains) {
  std::vector<Moved> moved;
  std::vector<std::int64_t> event_of;
  for (std::size_t k = 0; k < events.size(); ++k) {
    moved.insert(moved.end(), events[k].motion.displaced.begin(), events[k].motion.displaced.end());
    event_of.resize(moved.size(), static_cast<std::int64_t>(k));
  }
  w.write("/event_grains/event", column<std::int64_t>(event_of, [](std::int64_t k) { return k; }));
  write_grains(w, "/event_grains", moved, grains);
}

void write_events(artifact::Writer& w, const std::vector<EventRow>& ev) {
  const auto f64 = [&](const std::string& path, auto value) { w.write("/events/" + path, column<double>(ev, value)); };
  const auto i64 = [&](const std::string& path, auto value) {
    w.write("/events/" + path, column<std::int64_t>(ev, value));
  };
  f64("peak_time", [](const EventRow& e) { return e.peak_time_s; });
  f64("peak_forcing_time", [](const EventRow& e) { return e.peak_forcing_time_s; });
  f64("planet_distance", [](const EventRow& e) { return e.planet_distance_m; });
  f64("peak_kinetic_energy", [](const EventRow& e) { return e.samples.peak_J; });
  f64("key_col_kinetic_energy", [](const EventRow& e) { return e.samples.key_col_J; });
  f64("start_time", [](const EventRow& e) { return e.start_time_s; });
  f64("end_time", [](const EventRow& e) { return e.end_time_s; });
  i64("snapshot_before", [](const EventRow& e) { return e.snapshots.before; });
  i64("snapshot_after", [](const EventRow& e) { return e.snapshots.after; });
  i64("displaced_grains", [](const EventRow& e) { return e.motion.count(); });
  i64("surface_grains", [](const EventRow& e) { return e.motion.surface_count(); });
  f64("max_displacement_over_radius", [](const EventRow& e) { return e.motion.max_over_radius; });
}

void write_shape(artifact::Writer& w, const avalanche::Analysis& a) {
  w.write("/shape/axis", Eigen::Vector2d(a.bins.axis_x_m, a.bins.axis_y_m));
  w.write("/shape/profile_radius", a.bins.centres_m());
  w.write("/shape/height_before", a.height_before_m);
  w.write("/shape/height_after", a.height_after_m);
}

/// How finely the input resolves the events: when each peak happened and between which snapshots its grains moved.
std::vector<artifact::ErrorEstimate> resolution(const avalanche::Analysis& a, const avalanche::LocalRun& run) {
  double bracket_s = 0;
  for (const auto& e : a.events)
    bracket_s = std::max(bracket_s, run.snapshots.time_s(e.snapshots.after) - run.snapshots.time_s(e.snapshots.before));
  const VecX& t = run.series.time_s;
  const double sample_s = t.size() > 1 ? (t.tail(t.size() - 1) - t.head(t.size() - 1)).maxCoeff() : 0.0;
  return {
      {"energy_sample_interval", sample_s, "s", "largest interval between energy samples: a peak's time resolution"},
      {"event_bracket_span", bracket_s, "s",
       "longest interval between the snapshots that bracket an event: when its grains moved is known to this"}};
}

/// The local run's provenance, after checking that the hash it records for its input `name` is
/// `file`'s content: an analysis reads the very artifacts the run read.
artifact::Provenance check_input_of_local(const fs::path& file, const std::string& name, const fs::path& local_path) {
  const auto local = artifact::Reader(local_path, local::local_layout()).provenance();
  const auto it = local.input_hashes.find(name);
  const std::string hash = artifact::content_hash(file);
  if (it == local.input_hashes.end() || it->second != hash)
    throw InputError(
        InputProblem{file.string(), "content hash", hash.substr(0, 12),
                     "the hash " + local_path.string() + " records for its input '" + name + "' (" +
                         (it == local.input_hashes.end() ? std::string("none") : it->second.substr(0, 12)) + ")"});
  return local;
}

/// The planet's azimuth in the floor plane of the local run's site at perigee: its LOC position
/// interpolated linearly to time_from_perigee = 0.
double planet_azimuth_at_perigee(const fs::path& forcing, const fs::path& local_path) {
  const auto local = check_input_of_local(forcing, "forcing", local_path);
  const std::string site = YAML::Load(local.parameters_yaml)["site"].as<std::string>();
  const artifact::Reader f(forcing, frames::forcing_layout());
  const VecX t = f.vector("/time_from_perigee");
  const MatN3 planet = f.matrix("/sites/" + site + "/planet_position");
  const auto after = std::upper_bound(t.data(), t.data() + t.size(), 0.0) - t.data();
  if (after == 0 || after == t.size())
    throw InputError(InputProblem{forcing.string(), "/time_from_perigee", "a record without perigee",
                                  "samples before and after perigee"});
  const double w = -t(after - 1) / (t(after) - t(after - 1));
  const Eigen::RowVector3d at = (1 - w) * planet.row(after - 1) + w * planet.row(after);
  return std::atan2(at.y(), at.x());
}

/// The pile's μ_s, after checking that `sandpile` is the very pile the local run read (its content
/// hash is the one local.h5 records for its input 'sandpile').
double pile_mu_s(const fs::path& sandpile, const fs::path& local_path) {
  check_input_of_local(sandpile, "sandpile", local_path);
  return artifact::Reader(sandpile, granular::sandpile_layout()).scalar("/material/mu_s");
}

void run(cli::StageContext& ctx) {
  const avalanche::Settings settings = settings_from(ctx.params);
  const fs::path local_path = ctx.input("local");
  const bool with_rotation = ctx.params.text("kinetic_energy") == "total";
  avalanche::LocalRun run = read_local(local_path, with_rotation);
  if (ctx.inputs.count("sandpile")) run.pile_mu_s = pile_mu_s(ctx.input("sandpile"), local_path);
  if (ctx.inputs.count("forcing"))
    run.planet_azimuth_at_perigee_rad = planet_azimuth_at_perigee(ctx.input("forcing"), local_path);
  std::optional<avalanche::Reference> reference;
  if (ctx.inputs.count("reference"))
    reference = read_reference(ctx.input("reference"), run, with_rotation, settings.reference_window_s);
  const avalanche::Analysis a = avalanche::analyse(run, settings, reference, local_path.string());
  artifact::Writer w(ctx.output, avalanche::avalanche_layout());
  w.write_string("/classification", avalanche::to_string(a.outcome));
  w.write_string("/detection/baseline_source", a.baseline_source);
  w.write("/detection/time", run.series.from(run.window_start_s).time_s);
  w.write("/detection/level", a.level_J);
  write_events(w, a.events);
  write_event_grains(w, a.events, run.grains);
  w.write("/encounter/snapshots",
          Eigen::Matrix<std::int64_t, 2, 1>(a.encounter_snapshots.before, a.encounter_snapshots.after));
  write_grains(w, "/encounter", a.encounter.displaced, run.grains);
  write_shape(w, a);
  for (const auto& f : avalanche::summary_fields()) w.write_scalar("/summary/" + f.name, f.value(a));
  w.commit(ctx.provenance(resolution(a, run)));
  write_text_file(fs::path(ctx.output).replace_extension(".csv"), avalanche::summary_csv(a));
  if (a.safety)
    spdlog::info(
        "paper Eq. 8: theta_C = atan({:.2f}) - {:.2f} deg = {:.2f} deg against the largest slope change "
        "{:.3f} deg at the site: {}",
        a.safety->mu_s, a.safety->resting_slope_rad * deg_per_rad, a.safety->critical_slope_rad * deg_per_rad,
        a.safety->max_slope_change_rad * deg_per_rad,
        a.safety->critical_slope_rad <= 0 ? "theta_C <= 0, Eq. 8 cannot call this pile safe"
        : a.safety->safe()                ? "safe by Eq. 8"
                                          : "beyond theta_C: Eq. 8 predicts failure");
  spdlog::info("{} events above {:.3e} J ({}); {} grains displaced beyond {} radius, largest {:.3f} radii{}: {}",
               a.events.size(), a.baseline_J, a.baseline_source, a.encounter.count(),
               ctx.params.real("displacement_threshold"), a.encounter.max_over_radius,
               a.against_reference ? fmt::format("; against the reference {}, largest {:.3f} radii",
                                                 a.against_reference->count(), a.against_reference->max_over_radius)
                                   : "",
               avalanche::to_string(a.outcome));
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
