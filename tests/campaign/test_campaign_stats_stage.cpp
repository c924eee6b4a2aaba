// tidepile-campaign-stats end to end (issue 32): a synthetic campaign.csv with known event counts
// gives the known probabilities, intervals and test outcomes; two shards give what one table gives.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"

namespace fs = std::filesystem;
using tidepile::testing::bin;
using tidepile::testing::run_process;

namespace {

const fs::path dir = fs::temp_directory_path() / ("tidepile-campaign-stats-" + std::to_string(::getpid()));
const struct RemovedAtExit {
  ~RemovedAtExit() { fs::remove_all(dir); }
} removed_at_exit;

/// Rows of material × site × trajectory, an event in a row when `event(material, site, trajectory)`.
fs::path table(const std::string& name, const std::vector<std::string>& materials,
               bool (*event)(const std::string&, const std::string&, int)) {
  fs::create_directories(dir);
  std::ofstream out(dir / name);
  out << "material,site,trajectory,local.status,local.wall_time_s [s],avalanche.status,avalanche.wall_time_s [s],"
         "avalanche.summary.event_count [1],avalanche.summary.displaced_grains_against_reference [1],"
         "avalanche.summary.max_displacement_against_reference_over_radius [1]\n";
  for (const auto& m : materials)
    for (const char* site : {"p_x", "p_y", "p_z"})
      for (int t = 1; t <= 12; ++t)
        out << m << "," << site << "," << t << ",ran,10,ran,0.1," << (event(m, site, t) ? 2 : 0) << "," << t << ","
            << 0.1 * t << "\n";
  if (materials.front() == "gravel")
    out << "gravel,mp_x,1,FAILED,10,skipped,0,nan,nan,nan\n";  // not finished: not counted
  return dir / name;
}

bool by_material(const std::string& m, const std::string&, int t) {
  return m == "glass_beads" ? t % 3 != 0 : m == "smooth" ? t == 5 : false;  // glass 24/36, smooth 3/36, gravel 0
}
bool by_site(const std::string& m, const std::string& site, int) { return m == "glass_beads" && site == "p_y"; }

}  // namespace

TEST(CampaignStatsStage, KnownCountsGiveTheirProbabilitiesAndIntervals) {
  const auto csv = table("campaign.csv", {"gravel", "glass_beads", "smooth"}, by_material);
  const auto out = dir / "stats.h5";
  const auto r =
      run_process(bin("tidepile-campaign-stats") + " --quiet --in table=" + csv.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const tidepile::artifact::Reader a(out);
  EXPECT_EQ(a.strings("/groups/name"), (std::vector<std::string>{"glass_beads", "gravel", "smooth"}));
  EXPECT_EQ(a.vector("/groups/runs")(1), 36);  // the failed row is left out
  EXPECT_EQ(a.scalar("/summary/excluded_rows"), 1);
  EXPECT_DOUBLE_EQ(a.vector("/groups/probability")(0), 24.0 / 36);
  EXPECT_EQ(a.vector("/groups/events")(1), 0);
  EXPECT_EQ(a.vector("/groups/low")(1), 0.0);
  EXPECT_NEAR(a.vector("/groups/high")(1), 2.705543454 / (36 + 2.705543454), 1e-9);  // Wilson at k = 0: z²/(n+z²)
  // every material's events spread evenly over the sites: nothing to reject
  for (int g = 0; g < 3; ++g) EXPECT_GT(a.vector("/tests/site/p_permutation")(g), 0.5);
  // displaced grains = the trajectory number, three sites each: numpy.percentile(repeat(arange(1, 13), 3), q)
  const std::string grains = "/distributions/avalanche.summary.displaced_grains_against_reference/";
  EXPECT_EQ(a.vector(grains + "min")(1), 1);
  EXPECT_DOUBLE_EQ(a.vector(grains + "quartile_low")(1), 3.75);
  EXPECT_DOUBLE_EQ(a.vector(grains + "median")(1), 6.5);
  EXPECT_DOUBLE_EQ(a.vector(grains + "quartile_high")(1), 9.25);
  EXPECT_EQ(a.vector(grains + "max")(1), 12);
  EXPECT_DOUBLE_EQ(
      a.vector("/distributions/avalanche.summary.max_displacement_against_reference_over_radius/median")(0), 0.65);
  // three sites of 12 runs at glass beads' 2/3: the chi-square test at 10 % detects halves that differ by ~0.5
  const double detectable = a.vector("/tests/site/detectable_difference")(0);
  EXPECT_GT(detectable, 0.3);
  EXPECT_LT(detectable, 0.8);
}

TEST(CampaignStatsStage, ASiteDependenceIsFoundAndShardsGiveWhatOneTableGives) {
  const auto whole = table("whole.csv", {"glass_beads", "smooth"}, by_site);
  const auto glass = table("glass.csv", {"glass_beads"}, by_site), smooth = table("smooth.csv", {"smooth"}, by_site);
  const auto stats = [](const std::string& ins, const std::string& name) {
    const auto r = run_process(bin("tidepile-campaign-stats") + " --quiet " + ins + " --out " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return dir / name;
  };
  const auto one = stats("--in table=" + whole.string(), "one.h5");
  const auto two = stats("--in table[glass]=" + glass.string() + " --in table[smooth]=" + smooth.string(), "two.h5");
  const tidepile::artifact::Reader a(one), b(two);
  EXPECT_LT(a.vector("/tests/site/p_permutation")(0), 1e-3) << "glass beads slide at p_y only";
  EXPECT_EQ(a.vector("/tests/site/p_permutation")(1), 1.0) << "smooth: no event anywhere";
  EXPECT_GT(a.vector("/tests/trajectory_set/p_permutation")(0), 0.5) << "and evenly over the trajectory sets";
  for (const char* path : {"/groups/events", "/groups/runs", "/groups/low", "/groups/high", "/tests/site/statistic",
                           "/tests/site/p_permutation", "/tests/trajectory_set/p_chi_square"})
    EXPECT_EQ(a.vector(path), b.vector(path)) << path;
}

TEST(CampaignStatsStage, AMissingColumnIsNamedWithTheOnesThereAre) {
  const auto csv = table("campaign.csv", {"gravel"}, by_material);
  const auto r =
      run_process(bin("tidepile-campaign-stats") + " --quiet --set group_axis=materal --in table=" + csv.string() +
                  " --out " + (dir / "x.h5").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'materal': found no such column, expected one of: material, site"), std::string::npos)
      << r.output;
}

// A shard with one trajectory writes its flyby's columns to campaign-shared.csv, another shard has
// them in its table: the union is read. A point given twice (a shard committed twice) is refused.
TEST(CampaignStatsStage, ShardsWithOtherColumnsJoinAndARepeatedPointIsRefused) {
  const auto glass = table("glass2.csv", {"glass_beads"}, by_site);
  std::ifstream in(glass);
  std::ofstream wider(dir / "wider.csv");
  std::string line;
  for (int i = 0; std::getline(in, line); ++i)
    wider << (i == 0 ? "x,flyby.status,flyby.wall_time_s [s]" : "x,ran,1") << "," << line << "\n";
  wider.close();
  // the extra axis "x" would be another campaign: refused by name
  const auto bad = run_process(bin("tidepile-campaign-stats") + " --quiet --in table[a]=" + glass.string() +
                               " --in table[b]=" + (dir / "wider.csv").string() + " --out " + (dir / "w.h5").string());
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("'axes'"), std::string::npos) << bad.output;
  const auto smooth = table("smooth2.csv", {"smooth"}, by_site);
  {
    std::ifstream s(smooth);
    std::ofstream extra(dir / "smooth-extra.csv");
    for (int i = 0; std::getline(s, line); ++i) extra << line << (i == 0 ? ",flyby.summary.v [m/s]" : ",1") << "\n";
  }
  const auto joined =
      run_process(bin("tidepile-campaign-stats") + " --quiet --in table[a]=" + glass.string() +
                  " --in table[b]=" + (dir / "smooth-extra.csv").string() + " --out " + (dir / "j.h5").string());
  ASSERT_EQ(joined.exit_code, 0) << joined.output;
  EXPECT_EQ(tidepile::artifact::Reader(dir / "j.h5").vector("/groups/runs").sum(), 72);
  const auto twice = run_process(bin("tidepile-campaign-stats") + " --quiet --in table[a]=" + glass.string() +
                                 " --in table[b]=" + glass.string() + " --out " + (dir / "t.h5").string());
  EXPECT_EQ(twice.exit_code, 2) << twice.output;
  EXPECT_NE(twice.output.find("'matrix point': found glass_beads, p_x, 1, expected each point once"), std::string::npos)
      << twice.output;
}
