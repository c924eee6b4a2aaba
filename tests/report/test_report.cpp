// tidepile-report: figures drawn from artifacts made in the test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/vec.hpp"
#include "tidepile/workflow/runner.hpp"

namespace fs = std::filesystem;
using tidepile::testing::bin;
using tidepile::testing::run_process;

namespace {

/// Width and height from a PNG's IHDR chunk (bytes 16–23, big-endian).
std::pair<int, int> png_size(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char header[24] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  if (header[1] != 'P' || header[2] != 'N' || header[3] != 'G') return {0, 0};
  const auto be32 = [&](int at) {
    return header[at] << 24 | header[at + 1] << 16 | header[at + 2] << 8 | header[at + 3];
  };
  return {be32(16), be32(20)};
}

class ReportStage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("tidepile-report-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    ASSERT_EQ(sh(bin("tidepile-rubblepile") + " --quiet --out body.h5").exit_code, 0);
    for (const char* trajectory : {"1", "9"}) {
      ASSERT_EQ(sh(bin("tidepile-flyby") + " --quiet --set trajectory=" + trajectory +
                   " --in body=body.h5 --out flyby" + trajectory + ".h5")
                    .exit_code,
                0);
      ASSERT_EQ(
          sh(bin("tidepile-forcing") + " --quiet --set map_longitudes=12 --set map_latitudes=6 --in body=body.h5" +
             " --in flyby=flyby" + trajectory + ".h5 --out forcing" + trajectory + ".h5")
              .exit_code,
          0);
    }
  }
  /// A 40-grain gravel pile through a short window at perigee, its reference and its analysis
  /// (made once for the tests that use them).
  static void make_local_runs() {
    if (fs::exists(dir_ / "aval.h5")) return;
    const std::string local = bin("tidepile-local") +
                              " --quiet --in sandpile=pile.h5 --in forcing=forcing1.h5 --set start_distance=5.605"
                              " --set end_distance=5.605 --set hold=5";
    ASSERT_EQ(
        sh(bin("tidepile-sandpile") +
           " --quiet --set free_grains=40 --set floor_radius=0.25 --set outlet_radius=0.08 --set top_radius=0.12"
           " --set gravity=1e-3 --set outlet_height=0.1 --set cone_height=0.1 --set material=gravel --out pile.h5 "
           "&& " +
           local + " --out local.h5 && " + local + " --set no_flyby=true --out reference.h5 && " +
           bin("tidepile-avalanche") + " --quiet --in local=local.h5 --in reference=reference.h5 --out aval.h5")
            .exit_code,
        0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static tidepile::testing::ProcessResult sh(const std::string& command) {
    return run_process("cd " + dir_.string() + " && " + command);
  }
  static tidepile::testing::ProcessResult report(const std::string& forcing, const std::string& out) {
    return sh(bin("tidepile-report") + " --quiet --set dpi=50 --in body=body.h5 --in forcing=" + forcing + " --out " +
              out + "/report.h5");
  }
  static inline fs::path dir_;
};

}  // namespace

TEST_F(ReportStage, EveryFigureKindRendersAtTheExpectedSize) {
  const auto r = report("forcing1.h5", "a");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const tidepile::artifact::Reader index(dir_ / "a/report.h5");
  const auto figures = index.strings("/figures");
  EXPECT_EQ(figures.size(), 8u);  // body, poles, three maps (Δθ at perigee, largest |Δθ|, start slope), three sites
  EXPECT_NE(std::find(figures.begin(), figures.end(), "forcing-map-start-slope.png"), figures.end());
  for (const auto& f : figures) {
    EXPECT_GT(fs::file_size(dir_ / "a" / f), 5000u) << f;
    EXPECT_NE(png_size(dir_ / "a" / f).first, 0) << f;
  }
  EXPECT_EQ(png_size(dir_ / "a/forcing-poles-delta-slope.png"),
            (std::pair<int, int>{400, 225}));  // 8 × 4.5 in at 50 dpi
  EXPECT_EQ(png_size(dir_ / "a/body-projections.png"), (std::pair<int, int>{600, 210}));
  std::ifstream html(dir_ / "a/index.html");
  const std::string page((std::istreambuf_iterator<char>(html)), {});
  for (const auto& f : figures) EXPECT_NE(page.find("src=\"" + f + "\""), std::string::npos) << f;
}

TEST_F(ReportStage, TheImagesComeFromTheData) {
  ASSERT_EQ(report("forcing1.h5", "b").exit_code, 0);
  ASSERT_EQ(report("forcing1.h5", "c").exit_code, 0);
  ASSERT_EQ(report("forcing9.h5", "d").exit_code, 0);
  const auto hash = [&](const std::string& f) { return tidepile::sha256_file(dir_ / f); };
  EXPECT_EQ(hash("b/forcing-poles-delta-slope.png"), hash("c/forcing-poles-delta-slope.png"));  // same data, same image
  EXPECT_NE(hash("b/forcing-poles-delta-slope.png"), hash("d/forcing-poles-delta-slope.png"));  // other trajectory
  EXPECT_NE(hash("b/forcing-map-delta-slope-perigee.png"), hash("d/forcing-map-delta-slope-perigee.png"));
  EXPECT_EQ(hash("b/body-projections.png"), hash("d/body-projections.png"));  // the body did not change
}

TEST_F(ReportStage, AMissingDatasetIsNamed) {
  fs::copy_file(dir_ / "forcing1.h5", dir_ / "broken.h5", fs::copy_options::overwrite_existing);
  ASSERT_EQ(sh("/usr/bin/python3 -c \"import h5py; f = h5py.File('broken.h5', 'a'); del f['map/latitude']\" && " +
               tidepile::testing::reseal("broken.h5"))
                .exit_code,
            0);
  const auto r = report("broken.h5", "e");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("broken.h5: '/map/latitude': found nothing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "e/report.h5"));
}

// Issue 29, item 14: a local run holding NaN was drawn with rc 0; now it is refused before drawing,
// naming the file and the dataset.
TEST_F(ReportStage, ANonFiniteValueIsRefusedBeforeDrawing) {
  make_local_runs();
  fs::copy_file(dir_ / "local.h5", dir_ / "nan.h5", fs::copy_options::overwrite_existing);
  ASSERT_EQ(sh("/usr/bin/python3 -c \"import h5py; f = h5py.File('nan.h5', 'a'); "
               "f['series/kinetic_translational'][2] = float('nan')\" && " +
               tidepile::testing::reseal("nan.h5"))
                .exit_code,
            0);
  tidepile::testing::expect_refused(
      "cd " + dir_.string() + " && " + bin("tidepile-report") + " --quiet --in 'local[x=1]=nan.h5' --out n/report.h5",
      "nan.h5: '/series/kinetic_translational': found nan at element 2, expected finite values");
  EXPECT_FALSE(fs::exists(dir_ / "n/report.h5"));
}

// Issue 30, item 3: the report worked only beside its source tree (the script's path was compiled
// in, and `cmake --install` left the script out). Installed, then moved, it finds its script beside
// its bin/; a missing script is exit 2 naming the override.
TEST_F(ReportStage, InstalledAndMovedItFindsItsScript) {
  const fs::path prefix = dir_ / "prefix", moved = dir_ / "moved";
  const auto installed = run_process(std::string(TIDEPILE_CMAKE_COMMAND) + " --install " + TIDEPILE_BUILD_DIR +
                                     " --prefix " + prefix.string());
  ASSERT_EQ(installed.exit_code, 0) << installed.output;
  ASSERT_TRUE(fs::exists(prefix / "share/tidepile/report/tidepile_report.py"));
  fs::rename(prefix, moved);
  const std::string report = (moved / "bin/tidepile-report").string() + " --quiet --set dpi=50 --in body=body.h5";
  const auto drawn = sh(report + " --out installed/report.h5");
  ASSERT_EQ(drawn.exit_code, 0) << drawn.output;
  EXPECT_TRUE(fs::exists(dir_ / "installed/index.html"));
  tidepile::testing::expect_refused(
      "cd " + dir_.string() + " && TIDEPILE_REPORT_SCRIPT=/nonexistent/draw.py " + report + " --out none/report.h5",
      "/nonexistent/draw.py: 'TIDEPILE_REPORT_SCRIPT': found no drawing script there");
  fs::remove_all(moved);
}

// Gathered inputs (a workflow's {gather: local}): the pile's side view, the kinetic-energy curves of
// the local runs with their references, and each analysis's profile before and after.
TEST_F(ReportStage, LocalRunsAndAvalancheAnalysesFromGatheredInputs) {
  make_local_runs();
  const auto r =
      sh(bin("tidepile-report") +
         " --quiet --set dpi=50 --in 'sandpile[material=gravel]=pile.h5' --in 'local[material=gravel]=local.h5'"
         " --in 'reference[material=gravel]=reference.h5' --in 'avalanche[material=gravel]=aval.h5'"
         " --out f/report.h5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto figures = tidepile::artifact::Reader(dir_ / "f/report.h5").strings("/figures");
  ASSERT_EQ(figures.size(), 4u);
  EXPECT_EQ(figures[0], "sandpile-material-gravel.png");
  EXPECT_EQ(figures[1], "local-kinetic-energy.png");
  EXPECT_EQ(figures[2], "avalanche-profile-material-gravel.png");
  EXPECT_EQ(figures[3], "displaced-grains-material-gravel.png");  // top and side views, 10 × 4.2 in
  EXPECT_EQ(png_size(dir_ / "f/displaced-grains-material-gravel.png"), (std::pair<int, int>{500, 210}));
  EXPECT_EQ(png_size(dir_ / "f/sandpile-material-gravel.png"), (std::pair<int, int>{350, 130}));  // 7 × 2.6 in
  EXPECT_EQ(png_size(dir_ / "f/local-kinetic-energy.png"), (std::pair<int, int>{425, 240}));      // 8.5 × 4.8 in
  // a local.h5 given where an avalanche.h5 belongs is refused before drawing
  const auto wrong = sh(bin("tidepile-report") + " --quiet --in 'avalanche[x=1]=local.h5' --out g/report.h5");
  EXPECT_EQ(wrong.exit_code, 2) << wrong.output;
  EXPECT_NE(wrong.output.find("local.h5"), std::string::npos) << wrong.output;
}

// The paper's Eq. 8 beside the run (issue 28): with the pile it started from, the analysis gives
// θ_C = atan(μ_s) − θ_S (gravel: μ_s = 1.31, paper Table 1) and the margin to the largest slope
// change the run's site met; a pile that is not the run's own is refused by its content hash.
TEST_F(ReportStage, TheAvalancheSummaryCarriesThePapersEq8CheckOfItsOwnPile) {
  make_local_runs();
  const std::string avalanche = bin("tidepile-avalanche") + " --quiet --in local=local.h5 --in reference=reference.h5";
  ASSERT_EQ(sh(avalanche + " --in sandpile=pile.h5 --out eq8.h5").exit_code, 0);
  const tidepile::artifact::Reader a(dir_ / "eq8.h5");
  const double theta_s = a.scalar("/summary/slope_angle_before_deg");
  EXPECT_NEAR(a.scalar("/summary/critical_slope_deg"), std::atan(1.31) * 180 / M_PI - theta_s, 1e-12);
  const double change = a.scalar("/summary/max_site_slope_change_deg");
  EXPECT_GT(change, 0.0);
  EXPECT_NEAR(a.scalar("/summary/eq8_margin_deg"), a.scalar("/summary/critical_slope_deg") - change, 1e-12);
  EXPECT_TRUE(std::isnan(tidepile::artifact::Reader(dir_ / "aval.h5").scalar("/summary/critical_slope_deg")));
  ASSERT_EQ(sh(bin("tidepile-sandpile") +
               " --quiet --set free_grains=40 --set floor_radius=0.25 --set outlet_radius=0.08 --set top_radius=0.12"
               " --set gravity=1e-3 --set outlet_height=0.1 --set cone_height=0.1 --set material=gravel --set seed=2"
               " --out other-pile.h5")
                .exit_code,
            0);
  tidepile::testing::expect_refused(
      "cd " + dir_.string() + " && " + avalanche + " --in sandpile=other-pile.h5 --out eq8-other.h5",
      "records for its input 'sandpile'");
}

// Fig. 6 from gathered reshape runs (no flyby fixture needed): a small pile at two densities and
// its run without the planet; the figure changes when one run's data change.
TEST(ReportReshape, ShapeChangeAgainstDensityFromGatheredRuns) {
  const fs::path dir = fs::temp_directory_path() / ("tidepile-report-reshape-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto sh = [&](const std::string& command) { return run_process("cd " + dir.string() + " && " + command); };
  const std::string reshape = bin("tidepile-reshape") + " --quiet --threads 1 --in body=small.h5 --set material=gravel";
  ASSERT_EQ(
      sh(bin("tidepile-rubblepile") +
         " --quiet --set sphere_count=120 --set equivalent_radius=60 --set mass_source=density --out small.h5 && " +
         reshape + " --set bulk_density=2400 --out r2400.h5 && " + reshape +
         " --set bulk_density=500 --out r500.h5 && " + reshape +
         " --set bulk_density=2400 --set no_flyby=true --out r2400-ref.h5")
          .exit_code,
      0);
  const std::string inputs =
      " --in 'reshape[density=2400]=r2400.h5' --in 'reshape[density=500]=r500.h5'"
      " --in 'reshape[density=2400,ref=1]=r2400-ref.h5'";
  const auto r = sh(bin("tidepile-report") + " --quiet --set dpi=50" + inputs + " --out s/report.h5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto figures = tidepile::artifact::Reader(dir / "s/report.h5").strings("/figures");
  ASSERT_EQ(figures.size(), 1u);
  EXPECT_EQ(figures[0], "reshape-shape-change.png");
  EXPECT_EQ(png_size(dir / "s/reshape-shape-change.png"), (std::pair<int, int>{375, 240}));  // 7.5 × 4.8 in
  // without the 500 kg/m³ run the line has one point fewer: another image
  const auto fewer = sh(bin("tidepile-report") +
                        " --quiet --set dpi=50 --in 'reshape[density=2400]=r2400.h5'"
                        " --in 'reshape[density=2400,ref=1]=r2400-ref.h5' --out t/report.h5");
  ASSERT_EQ(fewer.exit_code, 0) << fewer.output;
  EXPECT_NE(tidepile::sha256_file(dir / "s/reshape-shape-change.png"),
            tidepile::sha256_file(dir / "t/reshape-shape-change.png"));
  fs::remove_all(dir);
}

// Work-precision figures from a study's campaign table (written here in the runner's layout): one
// per stage whose run time varies, none for a stage served by one instance; the data drive the image.
TEST(ReportCampaign, ErrorAgainstRunTimeForEachVaryingStage) {
  const fs::path dir = fs::temp_directory_path() / ("tidepile-report-campaign-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto write_campaign = [&](const std::string& name, double error_scale) {
    tidepile::artifact::Writer w(dir / name, tidepile::workflow::campaign_layout());
    w.write_strings("/axes/cadence", {"5", "10", "20"});
    w.write_strings("/stages/body/status", {"ran", "cached", "cached"});
    w.write("/stages/body/wall_time_s", tidepile::VecX::Constant(3, 1.0));
    w.write_strings("/stages/forcing/status", {"ran", "ran", "ran"});
    w.write("/stages/forcing/wall_time_s", tidepile::VecX(tidepile::VecX::LinSpaced(3, 3.0, 1.0)));
    w.write("/stages/forcing/values/interpolation_error",
            tidepile::VecX(error_scale * tidepile::VecX::LinSpaced(3, 1e-9, 1e-6)));
    w.write_attribute("/stages/forcing/values/interpolation_error", "name", "interpolation_error");
    w.write_attribute("/stages/forcing/values/interpolation_error", "column_unit", "m/s^2");
    tidepile::artifact::Provenance p;
    p.producer = "test";
    w.commit(p);
  };
  write_campaign("a.h5", 1.0);
  write_campaign("b.h5", 10.0);
  const auto report = [&](const std::string& file, const std::string& out) {
    return run_process("cd " + dir.string() + " && " + bin("tidepile-report") +
                       " --quiet --set dpi=50 --in 'campaign[study]=" + file + "' --out " + out + "/report.h5");
  };
  const auto r = report("a.h5", "a");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto figures = tidepile::artifact::Reader(dir / "a/report.h5").strings("/figures");
  ASSERT_EQ(figures.size(), 1u);  // body's run time does not vary
  EXPECT_EQ(figures[0], "work-precision-study-forcing.png");
  EXPECT_EQ(png_size(dir / "a/work-precision-study-forcing.png"), (std::pair<int, int>{375, 240}));
  ASSERT_EQ(report("b.h5", "b").exit_code, 0);
  EXPECT_NE(tidepile::sha256_file(dir / "a/work-precision-study-forcing.png"),
            tidepile::sha256_file(dir / "b/work-precision-study-forcing.png"));
  fs::remove_all(dir);
}

// A campaign's statistics (tidepile-campaign-stats on a table written here) give a forest plot of
// the groups' probabilities and a heat map of every run's events; another table, another image.
TEST(ReportCampaign, ForestPlotAndHeatMapFromCampaignStatistics) {
  const fs::path dir = fs::temp_directory_path() / ("tidepile-report-stats-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto stats = [&](const std::string& name, int shift) {
    std::ofstream csv(dir / (name + ".csv"));
    csv << "material,site,trajectory,avalanche.status,avalanche.wall_time_s [s],avalanche.summary.event_count [1],"
           "avalanche.summary.displaced_grains_against_reference [1],"
           "avalanche.summary.max_displacement_against_reference_over_radius [1]\n";
    for (const char* m : {"gravel", "glass_beads"})
      for (const char* site : {"p_x", "p_y"})
        for (int t = 1; t <= 4; ++t) csv << m << "," << site << "," << t << ",ran,1," << (t + shift) % 3 << ",1,0.1\n";
    csv.close();
    return run_process(bin("tidepile-campaign-stats") + " --quiet --set planned_runs=20 --in table=" +
                       (dir / (name + ".csv")).string() + " --out " + (dir / ("stats-" + name + ".h5")).string());
  };
  ASSERT_EQ(stats("a", 0).exit_code, 0);
  ASSERT_EQ(stats("b", 1).exit_code, 0);
  const auto report = [&](const std::string& name) {
    return run_process("cd " + dir.string() + " && " + bin("tidepile-report") +
                       " --quiet --set dpi=50 --in 'campaign_stats[c]=stats-" + name + ".h5' --out " + name +
                       "/report.h5");
  };
  const auto r = report("a");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const tidepile::artifact::Reader a(dir / "a/report.h5");
  EXPECT_EQ(a.strings("/figures"), (std::vector<std::string>{"forest-c.png", "heat-map-c.png"}));
  EXPECT_NE(a.strings("/captions")[0].find("on 16 of 20 planned runs"), std::string::npos) << a.strings("/captions")[0];
  ASSERT_EQ(report("b").exit_code, 0);
  EXPECT_NE(tidepile::sha256_file(dir / "a/heat-map-c.png"), tidepile::sha256_file(dir / "b/heat-map-c.png"));
  fs::remove_all(dir);
}
