// The stage conventions end to end, through a real executable (tidepile-params).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "run_process.hpp"

using tidepile::testing::bin;
using tidepile::testing::expect_refused;
using tidepile::testing::run_process;

namespace {
const std::string params_exe = bin("tidepile-params");
}

TEST(StageCli, HelpListsEveryDeclaredParameterWithUnitAndDefault) {
  const auto help = run_process(params_exe + " --help");
  ASSERT_EQ(help.exit_code, 0) << help.output;
  const auto printed = run_process(params_exe + " --print-params");
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  // Each --print-params line is "key: value  # [unit] doc": help must show the same key, unit and default.
  const std::regex line(R"(^(\w+): (\S+)  # (\[[^\]]*\])?.*$)");
  std::istringstream lines(printed.output);
  std::string text;
  int checked = 0;
  while (std::getline(lines, text)) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(text, m, line)) << text;
    const std::string key = m[1], value = m[2], unit = m[3];
    EXPECT_NE(help.output.find("  " + key + " "), std::string::npos) << key;
    EXPECT_NE(help.output.find(unit + ", default " + value), std::string::npos) << key << " " << unit << value;
    ++checked;
  }
  EXPECT_GE(checked, 10);
}

// `--KEY VALUE` is `--set KEY=VALUE` (issue 3 asks for `tidepile-params --material glass_beads`),
// with the same checks, and --set given as well overrides it.
TEST(StageCli, AParameterIsAlsoItsOwnOption) {
  const auto as_flag = run_process(params_exe + " --material gravel --radius_min 0.01 --print-params");
  const auto as_set = run_process(params_exe + " --set material=gravel --set radius_min=0.01 --print-params");
  ASSERT_EQ(as_flag.exit_code, 0) << as_flag.output;
  EXPECT_EQ(as_flag.output, as_set.output);
  EXPECT_NE(as_flag.output.find("material: gravel"), std::string::npos) << as_flag.output;
  const auto both = run_process(params_exe + " --material gravel --set material=smooth --print-params");
  EXPECT_NE(both.output.find("material: smooth"), std::string::npos) << both.output;
  const auto bad = run_process(params_exe + " --material sand");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("one of gravel, glass_beads, smooth, custom"), std::string::npos) << bad.output;
}

TEST(StageCli, UnknownKeyExitsTwoWithSuggestion) {
  const auto r = run_process(params_exe + " --set desnity=2000");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("did you mean 'density'"), std::string::npos) << r.output;
}

TEST(StageCli, BadValuesExitTwoNamingKeyValueAndExpectation) {
  const auto nan = run_process(params_exe + " --set gravity=nan");
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.output.find("'gravity': found 'nan', expected a finite number in m/s^2, >= 0"), std::string::npos)
      << nan.output;
  const auto range = run_process(params_exe + " --set eps_n=1.5");
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.output.find("in (0, 1]"), std::string::npos) << range.output;
  const auto type = run_process(params_exe + " --set material=sand");
  EXPECT_EQ(type.exit_code, 2);
  EXPECT_NE(type.output.find("one of gravel, glass_beads, smooth, custom"), std::string::npos) << type.output;
}

TEST(StageCli, ConfigFileErrorsNameTheFileAndLine) {
  const std::string dir = ::testing::TempDir();
  const std::string config = dir + "/tidepile-params-bad.yaml";
  ASSERT_EQ(run_process("printf 'density: 2500\\nradius_max: big\\n' > " + config).exit_code, 0);
  const auto r = run_process(params_exe + " --config " + config);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(config + ":2: 'radius_max': found 'big'"), std::string::npos) << r.output;
  const auto missing = run_process(params_exe + " --config " + dir + "/none.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("none.yaml"), std::string::npos) << missing.output;
}

TEST(StageCli, CommandLineMistakesExitTwo) {
  EXPECT_EQ(run_process(params_exe + " --no-such-option").exit_code, 2);
  EXPECT_EQ(run_process(params_exe + " --threads -1").exit_code, 2);
  EXPECT_EQ(run_process(params_exe + " --log-level loud").exit_code, 2);
  EXPECT_EQ(run_process(params_exe + " --set nokeyvalue").exit_code, 2);
}

TEST(StageCli, VersionAndSchema) {
  const auto v = run_process(params_exe + " --version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.output.rfind("tidepile-params ", 0), 0u) << v.output;
  const auto s = run_process(params_exe + " --emit-schema params");
  EXPECT_EQ(s.exit_code, 0);
  EXPECT_NE(s.output.find("\"title\": \"tidepile-params parameters\""), std::string::npos);
}

// Issue 29: an output path that would overwrite its own sidecar or an input, a directory as the
// output, and an input given twice are refused before any work (exit 2, naming what).
TEST(StageCli, OutputsThatWouldOverwriteAndRepeatedInputsAreRefused) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tidepile-stage-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir / "a_directory.h5");
  const std::string body = bin("tidepile-rubblepile") + " --quiet --set sphere_count=50";
  const std::string flyby = bin("tidepile-flyby") + " --quiet";
  ASSERT_EQ(run_process(body + " --out " + (dir / "b.h5").string()).exit_code, 0);
  expect_refused(body + " --out " + (dir / "b.xdmf").string(), "expected a path ending in .h5");
  expect_refused(body + " --out " + (dir / "a_directory.h5").string(), "a directory");
  const std::string in = " --in body=" + (dir / "b.h5").string();
  expect_refused(flyby + in + " --out " + (dir / "b.h5").string(), "not the input 'body'");
  expect_refused(flyby + in + in + " --out " + (dir / "f.h5").string(), "'--in body': found twice");
  // A FIFO as an input blocked the reader for ever; a directory as --config was read as empty.
  ASSERT_EQ(::mkfifo((dir / "fifo.h5").c_str(), 0600), 0);
  expect_refused(flyby + " --in body=" + (dir / "fifo.h5").string() + " --out " + (dir / "f.h5").string(),
                 "'--in body': found not a regular file");
  expect_refused(params_exe + " --config " + dir.string(), "'--config': found a directory");
  EXPECT_TRUE(fs::exists(dir / "b.h5"));
  fs::remove_all(dir);
}

// Issue 29, item 8: a full disk while the artifact is written (here the file-size limit, with
// SIGXFSZ ignored, as a full disk fails a write) crashed inside HDF5 at exit (rc 139). Now: exit 2
// with the reason, and nothing left. An output or an input that cannot be used is said at once.
TEST(StageCli, AFullDiskOrAnUnusablePathExitsTwoAndLeavesNothing) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tidepile-full-disk-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string body = bin("tidepile-rubblepile") + " --quiet --set sphere_count=50 --out ";
  expect_refused("ulimit -f 4; trap '' XFSZ; " + body + (dir / "b.h5").string(),
                 "cannot write " + (dir / "b.h5").string() + " (write failed: File too large)");
  EXPECT_TRUE(fs::is_empty(dir)) << "neither the artifact, its sidecar nor a temporary is left";
  std::ofstream(dir / "a_file") << "x";
  expect_refused(body + (dir / "a_file/b.h5").string(), "cannot make its directory " + (dir / "a_file").string());
  fs::create_symlink("loop_b", dir / "loop_a");
  fs::create_symlink("loop_a", dir / "loop_b");
  expect_refused(
      bin("tidepile-flyby") + " --in body=" + (dir / "loop_a").string() + " --out " + (dir / "f.h5").string(),
      "'--in body': found Too many levels of symbolic links");
  fs::remove_all(dir);
}

// Issue 29, item 15: a custom material's constant given with a named material was silently
// ignored; constants that no time step can serve (k_n = 1e-300) are warned of at once.
TEST(StageCli, MaterialConstantsAreUsedOrRefusedAndImpossibleOnesWarned) {
  expect_refused(params_exe + " --set k_n=1e-300",
                 "'k_n': found 1.0e-300 with material=glass_beads, expected material=custom");
  const auto soft = run_process(params_exe + " --set material=custom --set k_n=1e-300");
  EXPECT_EQ(soft.exit_code, 0) << soft.output;
  EXPECT_NE(soft.output.find("[warning] with the recommended dt: dt = "), std::string::npos) << soft.output;
  EXPECT_NE(soft.output.find("the pile's weight overlaps grains"), std::string::npos) << soft.output;
  EXPECT_EQ(run_process(params_exe).output.find("[warning]"), std::string::npos);
}

TEST(StageCli, ParamsCheckRejectsACoarseStepAndAcceptsTheRecommendedOne) {
  const auto ok = run_process(params_exe + " --check dt=1.0e-3");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const auto coarse = run_process(params_exe + " --check dt=0.01");
  EXPECT_EQ(coarse.exit_code, 2);
  EXPECT_NE(coarse.output.find("at least 10 are needed"), std::string::npos) << coarse.output;
  const auto unstable = run_process(params_exe + " --check dt=0.05");
  EXPECT_NE(unstable.output.find("stability limit"), std::string::npos) << unstable.output;
}
