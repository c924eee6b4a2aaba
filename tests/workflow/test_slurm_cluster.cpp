// Issue 33: the Slurm executor against a real one-node cluster: Debian's munged, slurmctld and
// slurmd, started by scripts/slurm-local-cluster.sh before these tests and stopped after them
// (tests/workflow/CMakeLists.txt, TIDEPILE_SLURM_TESTS). The stand-in scripts of test_runner.cpp
// keep the fast path; these decide.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/text_file.hpp"

namespace {

namespace fs = std::filesystem;
using tidepile::testing::bin;
using tidepile::testing::ProcessResult;
using tidepile::testing::run_process;

const std::string cluster_dir = TIDEPILE_SLURM_DIR;
const std::string slurm_env = "SLURM_CONF=" + cluster_dir + "/etc/slurm.conf ";

std::string real_sbatch() {
  const std::string found = run_process("command -v sbatch").output;
  return found.substr(0, found.find('\n'));
}

struct Sandbox {
  fs::path dir;
  explicit Sandbox(const std::string& name) {
    dir = fs::temp_directory_path() / ("tidepile-slurm-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "shim");
    // sbatch through a shim that logs each call, so that a test can count the submissions
    write("shim/sbatch",
          "#!/bin/sh\necho \"$*\" >> " + (dir / "sbatch.log").string() + "\nexec " + real_sbatch() + " \"$@\"\n");
    fs::permissions(dir / "shim/sbatch", fs::perms::owner_all, fs::perm_options::add);
  }
  ~Sandbox() { fs::remove_all(dir); }
  void write(const std::string& file, const std::string& text) const { std::ofstream(dir / file) << text; }
  /// A shell command in the sandbox, with the cluster's SLURM_CONF, its output and stderr captured.
  [[nodiscard]] ProcessResult shell(const std::string& command) const {
    return run_process("cd " + dir.string() + "; export " + slurm_env + " PATH=" + (dir / "shim").string() +
                       ":$PATH; { " + command + "; } 2>&1");
  }
  [[nodiscard]] std::string tidepile_slurm(const std::string& args) const {
    return bin("tidepile") + " run " + args + " --executor slurm --poll 1";
  }
  /// `tidepile run ARGS --executor slurm` in the background; once Slurm runs a job named `job`
  /// (its id in $job, the runner's pid in $pid), the shell lines `fault`; then the runner's exit
  /// status, printed as rc=N.
  [[nodiscard]] ProcessResult with_fault(const std::string& args, const std::string& job,
                                         const std::string& fault) const;
  /// sbatch calls made in this sandbox so far.
  [[nodiscard]] std::size_t submissions() const {
    const std::string log = tidepile::read_text_file(dir / "sbatch.log").value_or("");
    return static_cast<std::size_t>(std::count(log.begin(), log.end(), '\n'));
  }
  [[nodiscard]] double value(const std::string& stage_output) const {
    return tidepile::artifact::Reader(dir / ".tidepile/runs/wf/outputs" / stage_output).scalar("/value");
  }
};

/// Each artifact under `outputs` (its path below it) -> its content hash.
std::map<std::string, std::string> artifact_hashes(const fs::path& outputs) {
  std::map<std::string, std::string> hashes;
  for (const auto& p : fs::recursive_directory_iterator(outputs))
    if (p.is_regular_file() && p.path().extension() == ".h5")
      hashes[fs::relative(p.path(), outputs).string()] = tidepile::artifact::content_hash(p.path());
  return hashes;
}

std::size_t count(const std::string& text, const std::string& word) {
  std::size_t n = 0;
  for (auto at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

/// A command of scripts/slurm-local-cluster.sh on the tests' cluster (one of its faults).
std::string cluster_script(const std::string& command) {
  return "TIDEPILE_SLURM_DIR=" + cluster_dir + " " + std::string(TIDEPILE_SOURCE_DIR) +
         "/scripts/slurm-local-cluster.sh " + command;
}

/// Shell lines that wait (up to 120 s) until Slurm runs a job named `name`, then leave its id in $job.
std::string wait_until_running(const std::string& name) {
  return "for i in $(seq 600); do job=$(squeue -h -t RUNNING -n " + name +
         " -o %i); [ -n \"$job\" ] && break; sleep 0.2; done; ";
}

ProcessResult Sandbox::with_fault(const std::string& args, const std::string& job, const std::string& fault) const {
  return shell(tidepile_slurm(args) + " & pid=$!; " + wait_until_running(job) + fault + "; wait $pid; echo rc=$?");
}

}  // namespace

// The embedded quick workflow as Slurm batch jobs gives the local processes' artifacts, hash for
// hash (their content: the run times and hosts differ).
TEST(SlurmCluster, TheQuickWorkflowGivesTheLocalExecutorsArtifacts) {
  Sandbox box("quick");
  const auto on_slurm = box.shell(box.tidepile_slurm("-j 2 --store on-slurm"));
  ASSERT_EQ(on_slurm.exit_code, 0) << on_slurm.output;
  const auto local = box.shell(bin("tidepile") + " run -j 2 --store local");
  ASSERT_EQ(local.exit_code, 0) << local.output;
  const auto slurm_hashes = artifact_hashes(box.dir / "on-slurm/runs/apophis-2029-quick/outputs");
  const auto local_hashes = artifact_hashes(box.dir / "local/runs/apophis-2029-quick/outputs");
  EXPECT_GE(slurm_hashes.size(), 7u) << on_slurm.output;  // body, flyby, forcing, pile, local, avalanche, report
  EXPECT_EQ(slurm_hashes, local_hashes);
}

// A stage that Slurm stops at its time limit is reported as such; with `resubmits` it goes on from
// its checkpoint in a second job, and its log keeps both segments. (Slurm looks at time limits
// every 30 s or so: a 1-min limit stops a job 60-120 s in, so the stages take 130 s.)
TEST(SlurmCluster, AStageStoppedAtItsTimeLimitGoesOnFromItsCheckpointOrFails) {
  Sandbox box("time-limit");
  box.write("wf.yaml",
            "version: 1\nstages:\n"
            "  a: {run: teststage, params: {value: 1, steps: 130, step_s: 1}, time_limit_s: 60, resubmits: 1}\n"
            "  b: {run: teststage, params: {value: 2, steps: 130, step_s: 1}, time_limit_s: 60}\n");
  const auto r = box.shell(box.tidepile_slurm("wf.yaml -j 2"));
  EXPECT_EQ(r.exit_code, 1) << r.output;  // b failed
  EXPECT_TRUE(std::regex_search(r.output, std::regex("a ended as Slurm job [0-9]+ TIMEOUT: submitted again from its "
                                                     "checkpoint \\(1 of 1\\)")))
      << r.output;
  EXPECT_NE(r.output.find("ran a"), std::string::npos) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("b failed:\nended as Slurm job [0-9]+ TIMEOUT"))) << r.output;
  EXPECT_DOUBLE_EQ(box.value("a/a.h5"), 1.0);
  std::string log;
  for (const auto& p : fs::recursive_directory_iterator(box.dir / ".tidepile/objects"))
    if (p.path().filename() == "log.txt") log = tidepile::read_text_file(p.path()).value_or("");
  EXPECT_EQ(count(log, "== tidepile: segment started"), 2u) << log;
  EXPECT_NE(log.find("resuming at step"), std::string::npos) << log;
}

// scancel of a running job from outside: the runner reports CANCELLED, keeps the other stage's
// result, and a rerun redoes only the cancelled stage (from its checkpoint).
TEST(SlurmCluster, AJobCancelledFromOutsideIsRedoneAloneByARerun) {
  Sandbox box("scancel");
  box.write("wf.yaml",
            "version: 1\nstages:\n"
            "  a: {run: teststage, params: {value: 1, steps: 20, step_s: 1}}\n"
            "  b: {run: teststage, params: {value: 2, sleep_s: 2}}\n");
  const auto r = box.with_fault("wf.yaml -j 2", "tidepile-a", "sleep 3; scancel $job");
  EXPECT_NE(r.output.find("rc=1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("CANCELLED"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ran b"), std::string::npos) << r.output;
  const auto again = box.shell(box.tidepile_slurm("wf.yaml -j 2"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(count(again.output, "cached"), 1) << again.output;
  EXPECT_NE(again.output.find("resumed from step"), std::string::npos) << again.output;
  EXPECT_DOUBLE_EQ(box.value("a/a.h5"), 1.0);
}

// slurmctld stopped for 30 s mid-campaign and started again: the runner waits for it (its jobs run
// on meanwhile, and sbatch is retried), loses nothing and finishes. (squeue itself retries for
// about 18 s before it gives up: a shorter outage is only a slow squeue.)
TEST(SlurmCluster, ARestartedControllerLosesNothing) {
  Sandbox box("controller");
  box.write("wf.yaml",
            "version: 1\nmatrix: {v: [1, 2, 3, 4]}\nstages:\n"
            "  p: {run: teststage, params: {value: \"${v}\", sleep_s: 6}}\n");
  const auto r = box.with_fault("wf.yaml -j 2", "tidepile-p", cluster_script("restart-controller 30"));
  EXPECT_NE(r.output.find("rc=0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cannot be reached"), std::string::npos) << r.output;
  EXPECT_EQ(count(r.output, "ran p["), 4u) << r.output;
  for (int v = 1; v <= 4; ++v) EXPECT_DOUBLE_EQ(box.value("p/v=" + std::to_string(v) + ".h5"), v);
}

// A 200-run matrix stage goes to Slurm as one job array, and the stage gathering it as one job:
// two sbatch calls, every run's result in place.
TEST(SlurmCluster, AWideMatrixStageIsOneJobArray) {
  Sandbox box("array");
  std::string values;
  for (int v = 1; v <= 200; ++v) values += (v > 1 ? ", " : "") + std::to_string(v);
  box.write("wf.yaml", "version: 1\nmatrix: {v: [" + values +
                           "]}\nstages:\n"
                           "  p: {run: teststage, params: {value: \"${v}\"}}\n"
                           "  sum: {run: teststage, params: {value: 0}, inputs: {g: {gather: p}}}\n");
  const auto r = box.shell(box.tidepile_slurm("wf.yaml -j 200"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "ran p["), 200u) << r.output;
  EXPECT_EQ(box.submissions(), 2u) << tidepile::read_text_file(box.dir / "sbatch.log").value_or("");
  EXPECT_NE(tidepile::read_text_file(box.dir / "sbatch.log").value_or("").find("--array=0-199"), std::string::npos);
  EXPECT_DOUBLE_EQ(box.value("sum/sum.h5"), 200.0 * 201.0 / 2.0);
}

// The runner killed outright (SIGKILL) while its jobs are queued and running: the next run adopts
// them (no sbatch at all) instead of submitting them again, and every result arrives.
TEST(SlurmCluster, ARunnerKilledOutrightLeavesJobsTheNextRunAdopts) {
  Sandbox box("adopt");
  box.write("wf.yaml",
            "version: 1\nmatrix: {v: [1, 2, 3, 4]}\nstages:\n"
            "  p: {run: teststage, params: {value: \"${v}\", sleep_s: 8}}\n");
  const auto killed = box.with_fault("wf.yaml -j 4", "tidepile-p", "kill -KILL $pid");
  EXPECT_NE(killed.output.find("rc=137"), std::string::npos) << killed.output;
  ASSERT_EQ(box.submissions(), 1u);  // the four as one array
  const auto again = box.shell(box.tidepile_slurm("wf.yaml -j 4"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(count(again.output, "adopt p["), 4u) << again.output;
  EXPECT_EQ(box.submissions(), 1u) << again.output;
  for (int v = 1; v <= 4; ++v) EXPECT_DOUBLE_EQ(box.value("p/v=" + std::to_string(v) + ".h5"), v);
}

// A stage over its memory_mb is killed, and the runner says so: OUT_OF_MEMORY where the cluster
// enforces memory with cgroups, Slurm's "exceeded memory limit" where it polls (the local
// cluster's choice is in etc/memory-enforcement); the stage within its memory runs.
TEST(SlurmCluster, AStageOverItsMemoryIsReportedAsSuch) {
  Sandbox box("memory");
  box.write("wf.yaml",
            "version: 1\nstages:\n"
            "  big: {run: teststage, params: {hold_mb: 400, sleep_s: 6}, memory_mb: 100}\n"
            "  small: {run: teststage, params: {hold_mb: 20, sleep_s: 6}, memory_mb: 100}\n");
  const auto r = box.shell(box.tidepile_slurm("wf.yaml -j 2"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("ran small"), std::string::npos) << r.output;
  const std::string enforcement = tidepile::read_text_file(cluster_dir + "/etc/memory-enforcement").value_or("");
  if (enforcement.rfind("cgroup", 0) == 0) {
    EXPECT_TRUE(std::regex_search(r.output, std::regex("big failed:\nended as Slurm job [0-9]+ OUT_OF_MEMORY")))
        << r.output;
  } else {  // Slurm's messages, appended to the stage's log, which the run keeps
    const std::string log = tidepile::read_text_file(box.dir / ".tidepile/runs/wf/logs/big.log").value_or("");
    EXPECT_NE(log.find("exceeded memory limit"), std::string::npos) << r.output << log;
  }
}

// The node lost mid-job (slurmd killed; the controller marks it down 10-30 s later, the job
// NODE_FAIL, and the restarted slurmd ends its leftover step): the runner reports it and, with
// `resubmits`, submits the stage again, which goes on from its checkpoint once the node is back.
// The stage outlasts the controller's notice (60 s).
TEST(SlurmCluster, AStageOnALostNodeIsSubmittedAgain) {
  Sandbox box("node");
  box.write("wf.yaml",
            "version: 1\nstages:\n"
            "  a: {run: teststage, params: {value: 3, steps: 60, step_s: 1}, resubmits: 1}\n");
  const auto r = box.with_fault("wf.yaml", "tidepile-a", "sleep 4; " + cluster_script("restart-node"));
  EXPECT_NE(r.output.find("rc=0"), std::string::npos) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("a ended as Slurm job [0-9]+ NODE_FAIL: submitted again")))
      << r.output;
  EXPECT_EQ(box.submissions(), 2u) << r.output;
  EXPECT_DOUBLE_EQ(box.value("a/a.h5"), 3.0);
}
