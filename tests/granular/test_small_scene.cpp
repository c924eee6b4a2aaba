// The quick workflow's small-scene pile (issue 37): its settings, read from
// workflows/apophis-2029-quick.yaml itself, build a pile of each of the three materials whose
// free grains all stand on the floor disk (centres within the disk's outermost sphere centre,
// above its top). Gravel used to stall in a narrower funnel, smooth to spread off a smaller disk.
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/granular/layout.hpp"

namespace {
namespace fs = std::filesystem;
using tidepile::testing::bin;
using tidepile::testing::expect_refused;
using tidepile::testing::run_process;

/// The pile stage's parameters of the quick workflow as --set arguments, the material left out.
std::string quick_pile_settings() {
  const YAML::Node workflow = YAML::LoadFile(std::string(TIDEPILE_SOURCE_DIR) + "/workflows/apophis-2029-quick.yaml");
  std::string args;
  for (const auto& kv : workflow["stages"]["pile"]["params"]) {
    const auto key = kv.first.as<std::string>();
    if (key != "material") args += " --set " + key + "=" + kv.second.as<std::string>();
  }
  return args;
}

class SmallScene : public ::testing::TestWithParam<const char*> {};

TEST_P(SmallScene, TheQuickWorkflowsPileStandsOnItsFloorForEveryMaterial) {
  const fs::path dir = fs::temp_directory_path() / ("tidepile-small-scene-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / (std::string(GetParam()) + ".h5");
  const auto r = run_process(bin("tidepile-sandpile") + " --quiet --threads 1" + quick_pile_settings() +
                             " --set material=" + GetParam() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const tidepile::artifact::Reader pile(out, tidepile::granular::sandpile_layout());
  const auto position = pile.matrix("/grains/position");
  const auto fixed = pile.vector<std::uint8_t>("/grains/fixed");
  double disk_m = 0, floor_top_m = -1e9;
  for (Eigen::Index i = 0; i < position.rows(); ++i)
    if (fixed(i))
      disk_m = std::max(disk_m, std::hypot(position(i, 0), position(i, 1))),
      floor_top_m = std::max(floor_top_m, position(i, 2));
  int off_disk = 0, free_grains = 0;
  for (Eigen::Index i = 0; i < position.rows(); ++i) {
    if (fixed(i)) continue;
    ++free_grains;
    off_disk += std::hypot(position(i, 0), position(i, 1)) > disk_m || position(i, 2) < floor_top_m;
  }
  EXPECT_EQ(free_grains, 200);
  EXPECT_EQ(off_disk, 0) << GetParam() << ": grains off the floor disk of radius " << disk_m << " m";
  fs::remove_all(dir);
}

// Issue 29, item 15: what can be checked is checked before the build: a slope-fit band upside down
// (refused only after the whole build before), and a grain count no machine holds (std::bad_alloc,
// exit 1 before) are input errors, at once.
TEST(SandpileStage, ImpossibleSettingsAreRefusedBeforeTheBuild) {
  const std::string stage = bin("tidepile-sandpile") + " --quiet --out /tmp/never-written.h5";
  expect_refused(stage + " --set slope_fit_band=[0.8,0.2]",
                 "'slope_fit_band': found [0.8, 0.2], expected [low, high], low < high");
  // from the machine's memory, before any allocation (std::bad_alloc caught at the end was exit 2
  // too, but AddressSanitizer aborts on such a request: no test could run it there)
  expect_refused(stage + " --set free_grains=1000000000000", "'free_grains': found 1000000000000, expected at most");
  EXPECT_FALSE(fs::exists("/tmp/never-written.h5"));
}

INSTANTIATE_TEST_SUITE_P(Materials, SmallScene, ::testing::Values("gravel", "glass_beads", "smooth"));

}  // namespace
