// tidepile-report: the figures of a run, drawn from its artifacts by the field's standard tools
// (matplotlib, through scripts/report/tidepile_report.py), with an index page; the artifact
// report.h5 lists them. The artifacts are checked against their layouts here, before drawing.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/avalanche/layout.hpp"
#include "tidepile/body/layouts.hpp"
#include "tidepile/campaign/stats_layout.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/process.hpp"
#include "tidepile/core/progress.hpp"
#include "tidepile/frames/forcing_artifact.hpp"
#include "tidepile/granular/layout.hpp"
#include "tidepile/local/local_artifact.hpp"
#include "tidepile/reshape/reshape_artifact.hpp"
#include "tidepile/workflow/runner.hpp"

using namespace tidepile;
namespace fs = std::filesystem;

namespace {

const artifact::Layout& report_layout() {
  using artifact::DType;
  static const artifact::Layout layout{"tidepile.report",
                                       1,
                                       "Index of a report: figure files (beside this file) and their captions",
                                       {{"/figures", DType::str, {-1}, "", "figure file names, relative to this file"},
                                        {"/captions", DType::str, {-1}, "", "one caption per figure"},
                                        {"/index", DType::str, {}, "", "the HTML index page, relative to this file"}}};
  return layout;
}

cli::StageSpec make_spec() {
  cli::ParamTable t;
  t.text("title", "tidepile report", "title of the index page")
      .integer("dpi", "1", 100, "resolution of the PNG figures", cli::closed(30, 600))
      .flag("svg", false, "also write each figure as SVG");
  return {
      "report",
      "Figures and an index page drawn from a run's artifacts",
      "Draws, for each input given: the body model in three projections with its markers (paper Figs. 4-5); "
      "the flyby gives the figures' titles its trajectory; "
      "for a forcing: the slope change at the poles against time with the planet distance (Fig. 11), the "
      "surface maps of the slope change at perigee (Fig. 10), of its largest value and of the start slope, and F, "
      "theta, alpha "
      "against time at each site (Fig. 7); for sandpiles: the side view (Fig. 1); for local runs (and their "
      "references): the kinetic energy against time "
      "from perigee with the planet distance (Figs. 12-14); for avalanche analyses: the height profile of each pile "
      "before and after the encounter with its events and classification (Figs. 13-14) and the displaced grains "
      "(Fig. 12); for flexible rubble-pile runs: "
      "the largest shape change against bulk density with the Roche limits (Fig. 6); for a study's campaign table: "
      "each varying stage's error estimates against its run time; for campaign statistics: each group's event "
      "probability with its interval (forest plot) and the event column of every run (heat map). Writes PNG files and "
      "index.html "
      "(the scene, the run compared with the paper's own words and numbers, the figures, every artifact's "
      "provenance) beside the output artifact, which "
      "lists them. Needs python3 with matplotlib and h5py (Debian: python3-matplotlib python3-h5py). The drawing is "
      "share/tidepile/report/tidepile_report.py beside the bin/ this executable is in (build tree and installed "
      "tree alike); TIDEPILE_REPORT_SCRIPT=PATH and TIDEPILE_PYTHON=PATH in the environment override the script "
      "and the interpreter.",
      std::move(t),
      {{"body", "tidepile.body", "the body model", false},
       {"flyby", "tidepile.flyby", "the flyby (its trajectory, in the figures' titles)", false},
       {"forcing", "tidepile.forcing", "a forcing", false},
       {"sandpile", "tidepile.sandpile", "sandpiles (side view)", false, true},
       {"local", "tidepile.local", "local runs (kinetic energy against time)", false, true},
       {"reference", "tidepile.local", "their reference runs (no_flyby), drawn beside them", false, true},
       {"avalanche", "tidepile.avalanche", "avalanche analyses (pile profile before and after)", false, true},
       {"reshape", "tidepile.reshape", "flexible rubble-pile runs (shape change against bulk density)", false, true},
       {"campaign", "tidepile.campaign", "campaign tables of studies (campaign.h5: error against run time)", false,
        true},
       {"campaign_stats", "tidepile.campaign_stats",
        "campaign statistics (event probabilities: forest plot; runs: heat map of the event column)", false, true}},
      &report_layout(),
      "report/report.h5",
      {}};
}

std::string configured(const char* env, const char* fallback) {
  const char* value = std::getenv(env);
  return value != nullptr && *value != '\0' ? value : fallback;
}

/// Where the drawing script lies relative to this executable, in the build tree and in an
/// installed tree alike: bin/tidepile-report and share/tidepile/report/tidepile_report.py.
constexpr const char* script_beside_bin = "../share/tidepile/report/tidepile_report.py";

/// The drawing script: $TIDEPILE_REPORT_SCRIPT, else the one beside this executable's bin/.
fs::path report_script() {
  if (const char* value = std::getenv("TIDEPILE_REPORT_SCRIPT"); value != nullptr && *value != '\0') return value;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return (self.parent_path() / script_beside_bin).lexically_normal();
}

/// The script, checked before anything is drawn: a stage moved without its share/ says so.
fs::path existing_report_script() {
  const fs::path script = report_script();
  if (!fs::is_regular_file(script))
    throw InputError(InputProblem{script.string(), "TIDEPILE_REPORT_SCRIPT", "no drawing script there",
                                  "the script installed beside bin/ (" + std::string(script_beside_bin) +
                                      ") or TIDEPILE_REPORT_SCRIPT=PATH to scripts/report/tidepile_report.py"});
  return script;
}

void check_inputs(const cli::StageContext& ctx) {
  if (ctx.inputs.empty())
    throw InputError(InputProblem{"command line", "--in", "no inputs", "--in body=..., forcing=..., local=..."});
  if (ctx.inputs.count("body")) artifact::Reader(ctx.input("body"), body::body_layout()).check_values();
  if (ctx.inputs.count("flyby")) artifact::Reader(ctx.input("flyby"), body::flyby_layout()).check_values();
  if (ctx.inputs.count("forcing")) artifact::Reader(ctx.input("forcing"), frames::forcing_layout()).check_values();
  for (const std::string name : {"local", "reference"})
    for (const auto& [tag, path] : ctx.gathered(name)) artifact::Reader(path, local::local_layout()).check_values();
  for (const auto& [tag, path] : ctx.gathered("avalanche"))
    artifact::Reader(path, avalanche::avalanche_layout()).check_values();
  for (const auto& [tag, path] : ctx.gathered("sandpile"))
    artifact::Reader(path, granular::sandpile_layout()).check_values();
  for (const auto& [tag, path] : ctx.gathered("reshape"))
    artifact::Reader(path, reshape::reshape_layout()).check_values();
  for (const auto& [tag, path] : ctx.gathered("campaign"))
    artifact::Reader(path, workflow::campaign_layout()).check_values();
  for (const auto& [tag, path] : ctx.gathered("campaign_stats"))
    artifact::Reader(path, campaign::campaign_stats_layout()).check_values();
}

/// --NAME PATH for a single input, --NAME TAG PATH for each of a gathered one.
void add_input_arguments(const cli::StageContext& ctx, std::vector<std::string>& argv) {
  for (const auto& spec : ctx.spec.inputs) {
    if (!spec.many) {
      if (ctx.inputs.count(spec.name)) argv.insert(argv.end(), {"--" + spec.name, fs::absolute(ctx.input(spec.name))});
      continue;
    }
    for (const auto& [tag, path] : ctx.gathered(spec.name))
      argv.insert(argv.end(), {"--" + spec.name, tag, fs::absolute(path).string()});
  }
}

void run(cli::StageContext& ctx) {
  existing_report_script();  // before the inputs are read: the cheapest thing to find missing
  check_inputs(ctx);
  const fs::path dir = fs::absolute(ctx.output).parent_path();
  std::vector<std::string> argv = {configured("TIDEPILE_PYTHON", TIDEPILE_PYTHON),
                                   existing_report_script().string(),
                                   "--out-dir",
                                   dir.string(),
                                   "--title",
                                   ctx.params.text("title"),
                                   "--dpi",
                                   std::to_string(ctx.params.integer("dpi")),
                                   "--generated",
                                   utc_now_text()};
  if (ctx.params.flag("svg")) argv.emplace_back("--svg");
  add_input_arguments(ctx, argv);
  const Captured drawn = run_and_capture(argv);
  if (drawn.exit_code != 0)
    throw InputError(fmt::format("drawing failed ({} exited {}): {}", argv[1], drawn.exit_code, drawn.err));
  std::vector<std::string> figures, captions;
  std::istringstream lines(drawn.out);
  for (std::string line; std::getline(lines, line);) {
    const auto tab = line.find('\t');
    if (tab == std::string::npos) continue;
    figures.push_back(line.substr(0, tab));
    captions.push_back(line.substr(tab + 1));
  }
  artifact::Writer w(ctx.output, report_layout());
  w.write_strings("/figures", figures);
  w.write_strings("/captions", captions);
  w.write_string("/index", "index.html");
  w.commit(ctx.provenance({}));
  spdlog::info("{} figures and {}", figures.size(), (dir / "index.html").string());
}

}  // namespace

int main(int argc, char** argv) {
  cli::StageSpec spec = make_spec();
  // The figures are the script's: its bytes are part of this stage's code identity.
  spec.code_files = [] {
    const fs::path script = report_script();  // and the module it imports from its parent directory
    return std::vector<fs::path>{script, script.parent_path() / "report_index.py",
                                 script.parent_path().parent_path() / "sandpile_side_view.py"};
  };
  return cli::run_stage(argc, argv, spec, run);
}
