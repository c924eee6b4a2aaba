// The runner end to end: the real `tidepile` executable on workflows of the stand-in stage
// tidepile-teststage (value = its parameter + its inputs' values).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "run_process.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/text_file.hpp"

namespace fs = std::filesystem;
using tidepile::testing::bin;
using tidepile::testing::run_process;

namespace {

struct Sandbox {
  fs::path dir;
  explicit Sandbox(const std::string& name) {
    dir = fs::temp_directory_path() / ("tidepile-runner-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Sandbox() { fs::remove_all(dir); }
  fs::path write(const std::string& file, const std::string& text) const {
    std::ofstream(dir / file) << text;
    return dir / file;
  }
  [[nodiscard]] tidepile::testing::ProcessResult tidepile(const std::string& args) const {
    return run_process("cd " + dir.string() + " && " + bin("tidepile") + " " + args);
  }
  /// The runner with a terminal for its output (script(1)): what it drew there, stdout and stderr.
  [[nodiscard]] tidepile::testing::ProcessResult tidepile_on_a_terminal(const std::string& args) const {
    const std::string typescript = (dir / "typescript").string();
    auto r = run_process("cd " + dir.string() + " && script -qec '" + bin("tidepile") + " " + args + "' " + typescript +
                         " >/dev/null");
    r.output = tidepile::read_text_file(typescript).value_or("");
    return r;
  }
  [[nodiscard]] double value(const std::string& stage_output) const {
    return tidepile::artifact::Reader(dir / ".tidepile/runs/wf/outputs" / stage_output).scalar("/value");
  }
  [[nodiscard]] std::size_t entries() const {
    std::size_t n = 0;
    for (const auto& p : fs::recursive_directory_iterator(dir / ".tidepile/objects"))
      if (p.path().filename() == "meta.yaml") ++n;
    return n;
  }
};

/// Shell: waits (30 s at most) until the store holds `entries` published entries; a test that
/// signals the runner "after a finished" must not guess how long that takes (a sanitizer build
/// starts each process several times slower).
std::string wait_for_entries(const fs::path& dir, int entries) {
  return "i=0; until [ \"$(find " + (dir / ".tidepile/objects").string() +
         " -name meta.yaml 2>/dev/null | wc -l)\" -ge " + std::to_string(entries) +
         " ] || [ $i -ge 600 ]; do sleep 0.05; i=$((i+1)); done; ";
}

int count(const std::string& output, const std::string& what) {
  const std::regex pattern("(\\d+) " + what);
  std::smatch m;
  return std::regex_search(output, m, pattern) ? std::stoi(m[1]) : -1;
}

// a -> b -> c, and d alone; b takes its value from the matrix.
const char* chain = R"(version: 1
stages:
  a: {run: teststage, params: {value: 1}}
  b: {run: teststage, params: {value: 10}, inputs: {a: a}}
  c: {run: teststage, params: {value: 100}, inputs: {a: b}}
  d: {run: teststage, params: {value: 1000}}
)";

}  // namespace

TEST(Runner, RunsTheGraphThenCachesEverything) {
  Sandbox box("cache");
  box.write("wf.yaml", chain);
  const auto first = box.tidepile("run wf.yaml -j 2");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(count(first.output, "ran"), 4) << first.output;
  EXPECT_DOUBLE_EQ(box.value("c/c.h5"), 111.0);  // 100 + (10 + 1)
  const auto second = box.tidepile("run wf.yaml");
  EXPECT_EQ(second.exit_code, 0);
  EXPECT_EQ(count(second.output, "ran"), 0) << second.output;
  EXPECT_EQ(count(second.output, "cached"), 4) << second.output;
}

// Issue 29, items 2 and 3: a cached entry is used only while its meta.yaml reads and its output is
// what was published. An emptied meta.yaml, a truncated output and a deleted one are found,
// reported and rebuilt (they stayed "cached", or broke every later run); what the rebuilt stage
// gives again leaves its dependents cached.
TEST(Runner, ABrokenCachedEntryIsRebuilt) {
  Sandbox box("broken");
  box.write("wf.yaml", chain);
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);
  const fs::path outputs = box.dir / ".tidepile/runs/wf/outputs";
  const fs::path b = fs::canonical(outputs / "b/b.h5"), d = fs::canonical(outputs / "d/d.h5");
  fs::resize_file(b, fs::file_size(b) / 2);
  fs::remove(d);
  fs::resize_file(fs::canonical(outputs / "a/a.h5").parent_path() / "meta.yaml", 0);  // as a full disk left it
  const auto again = box.tidepile("run wf.yaml");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("store entry of b is broken: its output cannot be read"), std::string::npos)
      << again.output;
  EXPECT_NE(again.output.find("store entry of d is broken: its output.h5 is missing"), std::string::npos)
      << again.output;
  EXPECT_NE(again.output.find("store entry of a is broken: its meta.yaml is unreadable"), std::string::npos)
      << again.output;
  EXPECT_EQ(count(again.output, "ran"), 3) << again.output;  // a, b and d; c's input is b's same content
  EXPECT_DOUBLE_EQ(box.value("c/c.h5"), 111.0);
  EXPECT_EQ(count(box.tidepile("run wf.yaml").output, "cached"), 4);
}

TEST(Runner, OneChangedParameterRerunsExactlyItsDownstream) {
  Sandbox box("param");
  box.write("wf.yaml", chain);
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);
  std::string changed = chain;
  changed.replace(changed.find("value: 10}"), 10, "value: 20}");
  box.write("wf.yaml", changed);
  const auto dry = box.tidepile("run wf.yaml --dry-run");
  EXPECT_NE(dry.output.find("b                                            parameters changed"), std::string::npos)
      << dry.output;
  EXPECT_NE(dry.output.find("input a is rebuilt by b"), std::string::npos) << dry.output;
  const auto rerun = box.tidepile("run wf.yaml");
  EXPECT_EQ(count(rerun.output, "ran"), 2) << rerun.output;  // b and c; a and d cached
  EXPECT_EQ(count(rerun.output, "cached"), 2) << rerun.output;
  EXPECT_DOUBLE_EQ(box.value("c/c.h5"), 121.0);
}

TEST(Runner, FileInputsAreHashedByContent) {
  Sandbox box("file");
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 2);  // no such workflow yet: bad input
  box.write("seed.yaml", "a: {run: teststage, params: {value: 5}}\n");
  box.write("make.yaml",
            std::string("version: 1\nstore: .seed\nstages:\n  ") + "a: {run: teststage, params: {value: 5}}\n");
  ASSERT_EQ(box.tidepile("run make.yaml").exit_code, 0);
  fs::copy_file(box.dir / ".seed/runs/make/outputs/a/a.h5", box.dir / "input.h5");
  box.write("wf.yaml",
            "version: 1\nstages:\n  use: {run: teststage, params: {value: 1}, inputs: {a: {file: input.h5}}}\n");
  ASSERT_EQ(count(box.tidepile("run wf.yaml").output, "ran"), 1);
  fs::last_write_time(box.dir / "input.h5", fs::file_time_type::clock::now());  // touched, same content
  EXPECT_EQ(count(box.tidepile("run wf.yaml").output, "ran"), 0);
  box.write("make.yaml",
            std::string("version: 1\nstore: .seed\nstages:\n  ") + "a: {run: teststage, params: {value: 6}}\n");
  ASSERT_EQ(box.tidepile("run make.yaml").exit_code, 0);
  fs::copy_file(box.dir / ".seed/runs/make/outputs/a/a.h5", box.dir / "input.h5", fs::copy_options::overwrite_existing);
  const auto dry = box.tidepile("run wf.yaml -n");
  EXPECT_NE(dry.output.find("input changed (a)"), std::string::npos) << dry.output;
  EXPECT_EQ(count(box.tidepile("run wf.yaml").output, "ran"), 1);
  EXPECT_DOUBLE_EQ(box.value("use/use.h5"), 7.0);
}

TEST(Runner, AFailedStageSkipsOnlyItsDependents) {
  Sandbox box("fail");
  std::string failing = chain;
  failing.replace(failing.find("value: 10}"), 10, "value: 10, fail: true}");
  box.write("wf.yaml", failing);
  const auto r = box.tidepile("run wf.yaml -j 2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count(r.output, "ran"), 2) << r.output;  // a and d
  EXPECT_EQ(count(r.output, "failed"), 1) << r.output;
  EXPECT_EQ(count(r.output, "skipped"), 1) << r.output;
  EXPECT_NE(r.output.find("teststage asked to fail"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(box.dir / ".tidepile/runs/wf/logs/b.log"));
}

TEST(Runner, BadParametersAreReportedBeforeAnythingRuns) {
  Sandbox box("badparam");
  box.write("wf.yaml", "version: 1\nstages:\n  a: {run: teststage, params: {valeu: 1}}\n");
  const auto r = box.tidepile("run wf.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("wf.yaml:3: 'stages.a.params'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'value'"), std::string::npos) << r.output;
  box.write("wf.yaml", "version: 1\nstages:\n  a: {run: nosuchstage}\n");
  const auto missing = box.tidepile("run wf.yaml");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("tidepile-nosuchstage"), std::string::npos) << missing.output;
}

TEST(Runner, KilledRunLeavesNoHalfEntryAndResumesToTheSameResult) {
  Sandbox box("kill");
  const std::string slow =
      "version: 1\nstages:\n  a: {run: teststage, params: {value: 1}}\n"
      "  b: {run: teststage, params: {value: 2, sleep_s: 2}, inputs: {a: a}}\n";
  box.write("wf.yaml", slow);
  const auto killed =
      box.tidepile("run wf.yaml & pid=$!; " + wait_for_entries(box.dir, 1) + "kill -9 $pid; wait $pid; true");
  EXPECT_EQ(box.entries(), 1u) << killed.output;  // a finished, b was interrupted: no entry for b
  const auto resumed = box.tidepile("run wf.yaml");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(count(resumed.output, "ran"), 1);
  EXPECT_EQ(count(resumed.output, "cached"), 1);
  Sandbox clean("kill-reference");
  clean.write("wf.yaml", slow);
  ASSERT_EQ(clean.tidepile("run wf.yaml").exit_code, 0);
  EXPECT_EQ(tidepile::artifact::content_hash(box.dir / ".tidepile/runs/wf/outputs/b/b.h5"),
            tidepile::artifact::content_hash(clean.dir / ".tidepile/runs/wf/outputs/b/b.h5"));
}

// A stage that checkpoints (it accepts --resume) keeps its work directory when the run is stopped,
// and the next run continues it from its checkpoint instead of from the start; its artifact and
// the run's record (manifest, campaign table) then report the wall time of both segments. gc keeps the checkpoint while
// a recorded run still needs it, and removes it once none does.
TEST(Runner, AnInterruptedStageContinuesFromItsCheckpoint) {
  Sandbox box("resume-stage");
  const auto workflow = [&](int value) {
    box.write("wf.yaml", "version: 1\nstages:\n  a: {run: teststage, params: {value: " + std::to_string(value) +
                             ", steps: 8, step_s: 0.25}}\n");
  };
  // stop the run once the stage has written its first checkpoint (the command's `cd` is in the
  // background job: the poll names the store by its full path)
  const std::string stop_after_a_checkpoint = "run wf.yaml & pid=$!; for i in $(seq 400); do ls " +
                                              (box.dir / ".tidepile/tmp").string() +
                                              "/*.resume/output.h5.checkpoint.h5 >/dev/null 2>&1 && break; sleep "
                                              "0.05; done; kill -TERM $pid; wait $pid; true";
  workflow(3);
  const auto stopped = box.tidepile(stop_after_a_checkpoint);
  ASSERT_EQ(box.entries(), 0u) << stopped.output;
  const auto dry_gc = box.tidepile("gc -n wf.yaml");
  EXPECT_NE(dry_gc.output.find("and 0 interrupted"), std::string::npos) << dry_gc.output;  // the run needs it
  const auto resumed = box.tidepile("run wf.yaml");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(box.value("a/a.h5"), 3.0);
  std::string log;
  for (const auto& p : fs::recursive_directory_iterator(box.dir / ".tidepile/objects"))
    if (p.path().filename() == "log.txt") log = tidepile::read_text_file(p.path()).value_or("");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex("resuming at step (\\d+) of 8"))) << log;
  const int step = std::stoi(m[1]);
  EXPECT_GE(step, 1) << log;
  EXPECT_LE(step, 7) << log;
  // the runner says so when it starts the stage (issue 30, item 4: it said "new"), and names the log
  EXPECT_NE(resumed.output.find("start a (resumed from step " + std::to_string(step) + "); log: "), std::string::npos)
      << resumed.output;
  const double whole_s =
      tidepile::artifact::Reader(box.dir / ".tidepile/runs/wf/outputs/a/a.h5").provenance().wall_time_s;
  EXPECT_GE(whole_s, 0.25 * 8) << "both segments' steps";
  const auto manifest = tidepile::read_text_file(box.dir / ".tidepile/runs/wf/manifest.yaml").value_or("");
  ASSERT_TRUE(std::regex_search(manifest, m, std::regex("wall_s: ([0-9.e+]+)"))) << manifest;
  EXPECT_NEAR(std::stod(m[1]), whole_s, 1e-6) << "the run's record reports the whole run's time";
  // a checkpoint no recorded run refers to any more is removed by gc
  workflow(4);
  (void)box.tidepile(stop_after_a_checkpoint);
  workflow(3);
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);  // cached: the run now records only value 3
  const auto gc = box.tidepile("gc wf.yaml");
  EXPECT_NE(gc.output.find("and 1 interrupted"), std::string::npos) << gc.output;
  EXPECT_TRUE(fs::is_empty(box.dir / ".tidepile/tmp")) << gc.output;
}

// One at a time, a finished run's consumer goes before the next matrix point's run: the campaign's
// rows complete one by one, not all at its end.
TEST(Runner, AFinishedRunsConsumerGoesBeforeTheNextRun) {
  Sandbox box("deepest-first");
  box.write("wf.yaml",
            "version: 1\nmatrix: {x: [1, 2]}\nstages:\n"
            "  a: {run: teststage, params: {value: \"${x}\"}}\n"
            "  b: {run: teststage, params: {value: \"${x}\"}, inputs: {a: a}}\n");
  const auto r = box.tidepile("run wf.yaml -j 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::vector<std::size_t> at;
  for (const char* start : {"start a[x=1]", "start b[x=1]", "start a[x=2]", "start b[x=2]"})
    at.push_back(r.output.find(start));
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end()) && at.back() != std::string::npos) << r.output;
}

// A run stopped by a signal publishes what finished: its outputs, and the campaign table with the
// unfinished rows marked, so a long campaign can be read part-way.
TEST(Runner, InterruptedRunPublishesWhatFinished) {
  Sandbox box("interrupt");
  box.write("wf.yaml",
            "version: 1\nmatrix: {x: [1, 2]}\nstages:\n"
            "  a: {run: teststage, params: {value: \"${x}\"}}\n"
            "  b: {run: teststage, params: {value: \"${x}\", sleep_s: 5}, inputs: {a: a}}\n");
  // two at a time: both a's start together, and the run is stopped while the b's sleep
  const auto stopped = box.tidepile("run wf.yaml -j 2 & pid=$!; " + wait_for_entries(box.dir, 2) +
                                    "kill -TERM $pid; wait $pid; echo \"exit $?\"");
  EXPECT_NE(stopped.output.find("exit 130"), std::string::npos) << stopped.output;  // 128 + SIGINT, not 1
  const fs::path run = box.dir / ".tidepile/runs/wf";
  EXPECT_TRUE(fs::exists(run / "outputs/a/x=1.h5")) << stopped.output;
  EXPECT_TRUE(fs::exists(run / "outputs/a/x=2.h5")) << stopped.output;
  EXPECT_FALSE(fs::exists(run / "outputs/b")) << stopped.output;
  ASSERT_TRUE(fs::exists(run / "campaign.csv")) << stopped.output;
  std::ifstream csv(run / "campaign.csv");
  const std::string table((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  std::size_t unfinished = 0;
  for (auto at = table.find("will run"); at != std::string::npos; at = table.find("will run", at + 1)) ++unfinished;
  EXPECT_EQ(unfinished, 2u) << table;  // b at x = 1 and 2
}

// A stage that ends just as the run is stopped is published, not thrown away. The stand-in stops
// the runner (SIGSTOP) as it exits; the test then sends SIGTERM and SIGCONT, so the runner takes
// the signal while the stage's end is not yet handled (the wait cut short, or the stage reaped).
namespace {
/// Shell lines that wait (up to 20 s) until every child of `pid` has exited and is not yet reaped
/// (state Z): on a loaded machine a stage may take a while to finish exiting after it stopped the runner.
std::string wait_for_ended_children(const std::string& pid) {
  return "for i in $(seq 400); do [ -z \"$(awk -v p=" + pid +
         " '$4 == p && $3 != \"Z\"' /proc/[0-9]*/stat 2>/dev/null)\" ] && break; sleep 0.05; done; ";
}
}  // namespace

TEST(Runner, AStageThatEndsAsTheRunIsStoppedIsKept) {
  Sandbox box("ends-at-stop");
  box.write("wf.yaml",
            "version: 1\nstages:\n"
            "  a: {run: teststage, params: {value: 2}}\n"
            "  b: {run: teststage, params: {value: 1}, inputs: {a: a}}\n");
  const auto stopped =
      run_process("cd " + box.dir.string() + "; TIDEPILE_TESTSTAGE_STOP_RUNNER=1 " + bin("tidepile") +
                  " run wf.yaml & pid=$!; for i in $(seq 400); do grep -q '^State:.T' /proc/$pid/status && break; "
                  "sleep 0.05; done; " +
                  wait_for_ended_children("$pid") + "kill -TERM $pid; kill -CONT $pid; wait $pid; echo rc=$?");
  EXPECT_EQ(stopped.output.find("rc=0"), std::string::npos) << "the run reports its interruption";
  EXPECT_EQ(box.entries(), 1u) << stopped.output;
  EXPECT_TRUE(fs::exists(box.dir / ".tidepile/runs/wf/outputs/a/a.h5")) << stopped.output;
  const auto again = box.tidepile("run wf.yaml");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(count(again.output, "cached"), 1) << again.output;  // a is not run again
  EXPECT_EQ(box.value("b/b.h5"), 3.0);
}

TEST(Runner, ConcurrentRunnersShareOneEntryPerKey) {
  Sandbox box("concurrent");
  box.write("wf.yaml",
            "version: 1\nmatrix: {x: [1, 2, 3]}\nstages:\n"
            "  a: {run: teststage, params: {value: \"${x}\", sleep_s: 0.3}}\n"
            "  b: {run: teststage, params: {value: 1}, inputs: {a: a}}\n");
  const std::string runner = bin("tidepile") + " run wf.yaml -j 2";
  const auto both = run_process("cd " + box.dir.string() + "; " + runner + " > one.log 2>&1 & " + runner +
                                " > two.log 2>&1; r2=$?; wait $!; r1=$?; echo rc=$r1,$r2");
  EXPECT_NE(both.output.find("rc=0,0"), std::string::npos) << both.output;
  EXPECT_EQ(box.entries(), 6u);
  std::ifstream one(box.dir / "one.log"), two(box.dir / "two.log");
  const std::string log1((std::istreambuf_iterator<char>(one)), {}), log2((std::istreambuf_iterator<char>(two)), {});
  EXPECT_EQ(count(log1, "ran") + count(log2, "ran"), 6) << log1 << log2;  // each key built exactly once
}

TEST(Runner, CampaignTableHasOneRowPerMatrixPoint) {
  Sandbox box("campaign");
  box.write("wf.yaml",
            "version: 1\nmatrix: {x: [1, 2], y: [a, b, c]}\nstages:\n"
            "  s: {run: teststage, params: {value: \"${x}\", tag: \"${y}\"}}\n"
            "  shared: {run: teststage, params: {value: 5}}\n");
  ASSERT_EQ(box.tidepile("run wf.yaml -j 2").exit_code, 0);
  std::ifstream in(box.dir / ".tidepile/runs/wf/campaign.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 7u);
  // a stage one instance serves for every row is not repeated down the table (issue 30, item 6):
  // its values are written once, to campaign-shared.csv
  // and every angle in degrees, as the paper gives them (issue 30: rad beside deg misled)
  EXPECT_EQ(rows[0], "x,y,s.status,s.wall_time_s [s],s.made_up_error [1],s.made_up_tilt [deg]");
  const std::string shared = tidepile::read_text_file(box.dir / ".tidepile/runs/wf/campaign-shared.csv").value_or("");
  EXPECT_NE(shared.find("stage,column,unit,value\nshared,status,,ran\nshared,wall_time_s,s,"), std::string::npos)
      << shared;
  EXPECT_NE(shared.find("shared,made_up_error,1,0.005\n"), std::string::npos) << shared;
  EXPECT_EQ(rows[1].rfind("1,a,ran,", 0), 0u) << rows[1];
  EXPECT_NE(rows[6].find(",0.002,"), std::string::npos) << rows[6];             // 1e-3 × value 2
  EXPECT_NE(rows[6].find(",57.29577951308232"), std::string::npos) << rows[6];  // 0.5 × 2 rad = 180/π deg
  const tidepile::artifact::Reader h5(box.dir / ".tidepile/runs/wf/campaign.h5");
  EXPECT_EQ(h5.strings("/axes/y"), (std::vector<std::string>{"a", "b", "c", "a", "b", "c"}));
  EXPECT_EQ(h5.strings("/stages/s/status")[0], "ran");
  EXPECT_DOUBLE_EQ(h5.vector("/stages/s/values/made_up_error")(5), 2e-3);
  EXPECT_EQ(h5.attribute_string("/stages/s/values/made_up_error", "column_unit"), "1");
  EXPECT_EQ(h5.attribute_string("/stages/s/values/made_up_tilt", "column_unit"), "deg");
  EXPECT_DOUBLE_EQ(h5.vector("/stages/s/values/made_up_tilt")(5), 180.0 / M_PI);
  // a one-point shard keeps the stage that depends on the axes in its row
  ASSERT_EQ(box.tidepile("run wf.yaml --only x=2 --only y=c").exit_code, 0);
  const std::string point = tidepile::read_text_file(box.dir / ".tidepile/runs/wf.x-2.y-c/campaign.csv").value_or("");
  EXPECT_EQ(point.substr(0, point.find('\n')), rows[0]) << point;
  EXPECT_NE(point.find(",0.002,"), std::string::npos) << point;
}

TEST(Runner, ShowStatusDagAndGc) {
  Sandbox box("tools");
  box.write("wf.yaml", chain);
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);
  const auto show = box.tidepile("show c wf.yaml");
  EXPECT_NE(show.output.find("producer: tidepile-teststage"), std::string::npos) << show.output;
  EXPECT_NE(show.output.find("error made_up_error: 0.111"), std::string::npos) << show.output;
  EXPECT_NE(show.output.find("value: 100.0"), std::string::npos) << show.output;
  EXPECT_NE(box.tidepile("status wf.yaml").output.find("c                   1 cached    0 to run"), std::string::npos);
  EXPECT_NE(box.tidepile("dag wf.yaml --format dot").output.find("->"), std::string::npos);
  box.write("wf.yaml", "version: 1\nstages:\n  a: {run: teststage, params: {value: 1}}\n");
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);
  const auto gc = box.tidepile("gc wf.yaml");
  EXPECT_NE(gc.output.find("removed 3 unreferenced"), std::string::npos) << gc.output;
  EXPECT_EQ(box.entries(), 1u);
}

// Issue 30, item 5: an input name the stage does not take (a typo), a gather into a single input,
// or a required input left out is refused when the run is planned, naming file:line, and nothing
// runs: it was found only when the stage started, after its upstream had run.
TEST(Runner, AMisspeltOrMissingInputIsRefusedAtPlanTime) {
  Sandbox box("inputs");
  const auto refused = [&](const std::string& workflow, const std::string& message) {
    box.write("wf.yaml", "version: 1\nstages:\n  up: {run: teststage}\n" + workflow);
    for (const std::string command : {"run -n wf.yaml", "run wf.yaml"}) {
      const auto r = box.tidepile(command);
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    }
    EXPECT_FALSE(fs::exists(box.dir / ".tidepile/objects") && box.entries() > 0) << "something ran";
  };
  refused("  down: {run: teststage, inputs: {aa: up}}\n",
          "wf.yaml:4: 'stages.down.inputs.aa': found an input tidepile-teststage does not take, expected one of its "
          "inputs (did you mean 'a'?)");
  refused("  down: {run: teststage, inputs: {a: {gather: up}}}\n",
          "'stages.down.inputs.a': found {gather: up}, expected a single input: 'a' does not gather");
  refused("  down: {run: avalanche, inputs: {reference: up}}\n",
          "'stages.down.inputs': found no input 'local', expected the inputs tidepile-avalanche requires");
}

// Issue 29, item 16: a store that cannot be made (a file in its place) or written is exit 2,
// named, before any stage runs; it was exit 1 from an uncaught filesystem error.
TEST(Runner, AStoreThatCannotBeWrittenIsRefused) {
  Sandbox box("unwritable");
  box.write("wf.yaml", chain);
  box.write("a_file", "not a store");
  tidepile::testing::expect_refused(
      "cd " + box.dir.string() + " && " + bin("tidepile") + " run wf.yaml --store a_file",
      "'--store': found '" + (box.dir / "a_file/objects").string() + "': Not a directory");
}

// Issue 30, item 6: the dry run ends with what the plan costs, from the run times the store has
// recorded: an instance at its own last run time, a new one at its stage's median, none for a
// stage never run.
TEST(Runner, TheDryRunEstimatesTheCostFromRecordedRunTimes) {
  Sandbox box("estimate");
  const auto workflow = [&](const std::string& points) {
    box.write("wf.yaml", "version: 1\nmatrix: {x: [" + points +
                             "]}\nstages:\n"
                             "  a: {run: teststage, params: {value: \"${x}\", sleep_s: 0.2}}\n");
  };
  workflow("1, 2");
  const auto fresh = box.tidepile("run -n wf.yaml");
  EXPECT_NE(fresh.output.find("2 instances to run; 2 of stages never run in this store (no estimate)"),
            std::string::npos)
      << fresh.output;
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);
  EXPECT_NE(box.tidepile("run -n wf.yaml").output.find("nothing to run: every instance is cached"), std::string::npos);
  workflow("1, 2, 3, 4");
  const auto grown = box.tidepile("run -n wf.yaml -j 2");
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(grown.output, m,
                        std::regex("2 instances to run; 2 of them from recorded run times: ([0-9.]+) s of stage "
                                   "time, about ([0-9.]+) s of wall time at -j 2")))
      << grown.output;
  EXPECT_GE(std::stod(m[1]), 2 * 0.2) << "two new instances at the median of the two recorded (>= 0.2 s each)";
  EXPECT_NEAR(std::stod(m[2]), std::stod(m[1]) / 2, 0.051);
}

// Issue 30, item 4: while a stage runs, the runner shows its latest progress line (percent and
// the stage's ETA, read from its log) and an ETA of its own; without a terminal as plain lines.
TEST(Runner, ItShowsTheRunningStagesProgressAndItsOwnEta) {
  Sandbox box("progress");
  box.write("wf.yaml", R"(version: 1
stages:
  slow: {run: teststage, params: {steps: 8, step_s: 0.4}}
  after: {run: teststage, inputs: {a: slow}}
)");
  const auto run = box.tidepile("run wf.yaml --progress-every 0.5 2>&1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::regex line(
      R"(progress: slow (\d+)% \([0-9.]+ of 3\.2 s simulated\) ETA (\d+)s \| 1 waiting \| wall \d+s, ETA (>= )?(\d+)s)");
  std::vector<int> percents;
  for (auto it = std::sregex_iterator(run.output.begin(), run.output.end(), line); it != std::sregex_iterator(); ++it) {
    percents.push_back(std::stoi((*it)[1]));
    // 3.2 s of steps: the stage's own ETA is at most what is left of them
    EXPECT_LE(std::stoi((*it)[2]), 4) << it->str();
    EXPECT_EQ((*it)[3], ">= ") << "'after' has no recorded run time: the run's ETA is a lower bound";
  }
  ASSERT_GE(percents.size(), 2U) << run.output;
  EXPECT_TRUE(std::is_sorted(percents.begin(), percents.end())) << run.output;
  EXPECT_GT(percents.back(), percents.front()) << run.output;
}

// On a terminal (script(1) gives the runner one) the same progress is one line redrawn in place
// (carriage return, erase line), below the log, and erased at the end.
TEST(Runner, OnATerminalItsProgressIsOneLineRedrawnInPlace) {
  // a machine without pseudo-terminals (a chroot without /dev/pts) cannot give the runner one:
  // both ends must open
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  const char* slave_name =
      master >= 0 && ::grantpt(master) == 0 && ::unlockpt(master) == 0 ? ::ptsname(master) : nullptr;
  const int slave = slave_name != nullptr ? ::open(slave_name, O_RDWR | O_NOCTTY) : -1;
  const std::string why = std::strerror(errno);
  if (slave >= 0) ::close(slave);
  if (master >= 0) ::close(master);
  if (slave < 0) GTEST_SKIP() << "no pseudo-terminal here (" << why << ")";
  Sandbox box("progress-tty");
  box.write("wf.yaml", "version: 1\nstages:\n  slow: {run: teststage, params: {steps: 6, step_s: 0.4}}\n");
  const auto run = box.tidepile_on_a_terminal("run wf.yaml");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(std::regex_search(
      run.output,
      std::regex("\r\x1b\\[Kslow \\d+% \\([0-9.]+ of 2\\.4 s simulated\\) ETA \\d+s \\| wall \\d+s, ETA \\d+s")))
      << run.output;
  EXPECT_EQ(run.output.find("progress: "), std::string::npos) << "no plain progress lines on a terminal";
  const auto ran = run.output.find("[info] ran slow");
  ASSERT_NE(ran, std::string::npos) << run.output;
  EXPECT_EQ(run.output.substr(ran - 4, 4), "\r\x1b[K") << "a log line first erases the status line";
  EXPECT_NE(run.output.find("\r\x1b[K1 instances: 1 ran"), std::string::npos) << "erased before the summary";
}

// Issue 30, item 6: `show` of a stage without an artifact looked for output.h5 and failed; it
// prints what the stage printed. `--force STAGE WORKFLOW` took the workflow as a second stage.
TEST(Runner, ShowAStdoutStageAndForceBeforeTheWorkflow) {
  Sandbox box("show-force");
  box.write("wf.yaml",
            "version: 1\nstages:\n  a: {run: teststage, params: {value: 1}}\n"
            "  contact: {run: params, params: {material: gravel}}\n");
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);
  const auto show = box.tidepile("show contact wf.yaml");
  EXPECT_EQ(show.exit_code, 0) << show.output;
  EXPECT_NE(show.output.find("stdout.txt"), std::string::npos) << show.output;
  EXPECT_NE(show.output.find("gravel"), std::string::npos) << show.output;
  const auto forced = box.tidepile("run --force a wf.yaml");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_EQ(count(forced.output, "ran"), 1) << forced.output;
  EXPECT_EQ(count(forced.output, "cached"), 1) << forced.output;
  // `tidepile dry-run` (a word people try) points at `run -n`; a misspelt subcommand at the right one
  tidepile::testing::expect_refused("cd " + box.dir.string() + " && " + bin("tidepile") + " dry-run wf.yaml",
                                    "a dry run is `tidepile run -n`");
  tidepile::testing::expect_refused("cd " + box.dir.string() + " && " + bin("tidepile") + " stauts wf.yaml",
                                    "did you mean `tidepile status`?");
  // a bare `tidepile` runs the default workflow where it stands: --help says so
  const auto help = box.tidepile("--help");
  EXPECT_NE(help.output.find("it runs the embedded default workflow (apophis-2029-quick) with its store in "
                             "./.tidepile of the current directory"),
            std::string::npos)
      << help.output;
}

// Issue 29, item 1: gc during a run keeps what the run has published or used (it has written no
// manifest yet): here a, published before gc, is still there when c needs it.
TEST(Runner, GcDuringARunKeepsItsEntries) {
  Sandbox box("gc-live");
  box.write("wf.yaml",
            "version: 1\nstages:\n  a: {run: teststage, params: {value: 1}}\n"
            "  b: {run: teststage, params: {sleep_s: 3}, inputs: {a: a}}\n"
            "  c: {run: teststage, inputs: {a: a, b: b}}\n");
  const auto r = run_process("cd " + box.dir.string() + " && { " + bin("tidepile") +
                             " run wf.yaml > run.log 2>&1 & pid=$!; " + wait_for_entries(box.dir, 1) + bin("tidepile") +
                             " gc wf.yaml; wait $pid; echo \"run exit $?\"; cat run.log; }");
  EXPECT_NE(r.output.find("removed 0 unreferenced entries"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("kept 1 entries of the 1 runs in progress"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("run exit 0"), std::string::npos) << r.output;
  EXPECT_DOUBLE_EQ(box.value("c/c.h5"), 1.0 + (1.0 + 1.0) + 1.0);  // c = a + b + 1, b = a + 1
  const auto after = box.tidepile("gc wf.yaml");                   // the run is over: its manifest keeps all three
  EXPECT_NE(after.output.find("removed 0 unreferenced entries"), std::string::npos) << after.output;
  EXPECT_EQ(box.entries(), 3u);
}

// Issue 29, item 11: two runners that finish together both succeed (outputs/ was removed and
// rebuilt in place, and one of them failed in 7 of 30 trials); the tree is switched whole and its
// links are relative, so a copy of the store (cp -a) still resolves them.
TEST(Runner, TwoRunnersFinishingTogetherAndACopiedStore) {
  Sandbox box("together");
  box.write("wf.yaml", chain);
  ASSERT_EQ(box.tidepile("run wf.yaml").exit_code, 0);
  const std::string run = bin("tidepile") + " run wf.yaml > /dev/null 2>&1";
  for (int trial = 0; trial < 15; ++trial) {
    const auto r = run_process("cd " + box.dir.string() + " && { " + run + " & p=$!; " + run +
                               "; b=$?; wait $p; a=$?; echo \"exits $a $b\"; }");
    ASSERT_NE(r.output.find("exits 0 0"), std::string::npos) << "trial " << trial << ": " << r.output;
  }
  EXPECT_DOUBLE_EQ(box.value("c/c.h5"), 111.0);
  const fs::path copy = box.dir.parent_path() / (box.dir.filename().string() + "-copy");
  ASSERT_EQ(run_process("cp -a " + box.dir.string() + " " + copy.string()).exit_code, 0);
  fs::remove_all(box.dir / ".tidepile");  // the original is gone: the copy's links must not point into it
  EXPECT_DOUBLE_EQ(tidepile::artifact::Reader(copy / ".tidepile/runs/wf/outputs/c/c.h5").scalar("/value"), 111.0);
  EXPECT_TRUE(fs::exists(copy / ".tidepile/runs/wf/outputs/c/c.d/log.txt"));
  // the manifest's paths are relative to it (issue 30, item 2): each resolves in the copy
  const fs::path run_dir = copy / ".tidepile/runs/wf";
  std::ifstream manifest(run_dir / "manifest.yaml");
  int outputs = 0;
  for (std::string line; std::getline(manifest, line);)
    if (const auto at = line.find("output: "); at != std::string::npos) {
      const fs::path output = line.substr(at + 8);
      EXPECT_TRUE(output.is_relative()) << output;
      EXPECT_TRUE(fs::exists(run_dir / output)) << output;
      ++outputs;
    }
  EXPECT_EQ(outputs, 4);
  fs::remove_all(copy);
}

// Issue 29, item 10: parameter values reach the stage as the YAML the workflow meant. A text that
// starts with '[' stays text (it was pasted raw and refused); a value with a line break cannot add
// keys to the stage's block (one such value injected `value: 7` below).
TEST(Runner, ParameterValuesCannotInjectKeys) {
  Sandbox box("inject");
  box.write("wf.yaml",
            "version: 1\nstages:\n"
            "  a: {run: teststage, params: {tag: \"[draft] first try\"}}\n"
            "  b: {run: teststage, params: {tag: \"[1, 2]\\nvalue: 7\"}}\n");
  const auto r = box.tidepile("run wf.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_DOUBLE_EQ(box.value("a/a.h5"), 1.0);
  EXPECT_DOUBLE_EQ(box.value("b/b.h5"), 1.0);  // not 7: the line break stayed inside the tag
  const auto tag =
      tidepile::artifact::Reader(box.dir / ".tidepile/runs/wf/outputs/b/b.h5").provenance().parameters_yaml;
  EXPECT_NE(tag.find("value: 1"), std::string::npos) << tag;
}

TEST(Runner, EmbeddedDefaultWorkflowRunsThenIsCached) {
  Sandbox box("default");
  const auto first = box.tidepile("run -j 2");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(count(first.output, "cached"), 0) << first.output;
  const auto second = box.tidepile("");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(count(second.output, "ran"), 0) << second.output;
  // Issue 30, item 6: the same workflow as a file, run from the same directory, uses the same
  // store (it used workflows/.tidepile, beside the file, and ran everything again).
  fs::create_directories(box.dir / "workflows");
  fs::copy_file(fs::path(TIDEPILE_SOURCE_DIR) / "workflows/apophis-2029-quick.yaml",
                box.dir / "workflows/apophis-2029-quick.yaml");
  const auto as_file = box.tidepile("run -n workflows/apophis-2029-quick.yaml");
  ASSERT_EQ(as_file.exit_code, 0) << as_file.output;
  EXPECT_NE(as_file.output.find("nothing to run: every instance is cached"), std::string::npos) << as_file.output;
  EXPECT_FALSE(fs::exists(box.dir / "workflows/.tidepile"));
}

TEST(Runner, ForceAndCodeChangeRerunWithTheirReasons) {
  Sandbox box("force");
  // A stage whose --version we control: a wrapper around the test stage.
  const fs::path stages = box.dir / "stages";
  fs::create_directories(stages);
  box.write("version.txt", "tidepile-versioned 1.0\n");
  const fs::path wrapper = box.write("stages/tidepile-versioned", "#!/bin/sh\n[ \"$1\" = --version ] && exec cat " +
                                                                      (box.dir / "version.txt").string() + "\nexec " +
                                                                      bin("tidepile-teststage") + " \"$@\"\n");
  fs::permissions(wrapper, fs::perms::owner_all);
  box.write("wf.yaml",
            "version: 1\nstages:\n  a: {run: versioned, params: {value: 1}}\n"
            "  b: {run: teststage, inputs: {a: a}}\n");
  const std::string args = " wf.yaml --stage-path " + stages.string();
  ASSERT_EQ(box.tidepile("run" + args).exit_code, 0);
  const auto forced = box.tidepile("run" + args + " --force a -n");
  EXPECT_NE(forced.output.find("forced (--force a)"), std::string::npos) << forced.output;
  EXPECT_NE(forced.output.find("input a is rebuilt by a"), std::string::npos) << forced.output;
  const auto forced_run = box.tidepile("run" + args + " --force a");
  EXPECT_EQ(count(forced_run.output, "ran"), 1) << forced_run.output;  // same output: b stays cached
  box.write("version.txt", "tidepile-versioned 1.1\n");
  const auto changed = box.tidepile("run" + args + " -n");
  EXPECT_NE(changed.output.find("code changed (tidepile-versioned 1.0 -> tidepile-versioned 1.1)"), std::string::npos)
      << changed.output;
  EXPECT_EQ(box.tidepile("run wf.yaml --force nosuch").exit_code, 2);
  // With a code line the key follows the code, not the label: a new label on the same code (a
  // commit to the docs) keeps the entry; other code under the same label (an edit of a "-dirty"
  // tree) reruns it.
  box.write("version.txt", "tidepile-versioned 1.1\ncode sha256:aaaa\n");
  ASSERT_EQ(box.tidepile("run" + args).exit_code, 0);
  box.write("version.txt", "tidepile-versioned 1.2\ncode sha256:aaaa\n");
  const auto relabelled = box.tidepile("run" + args);
  EXPECT_EQ(count(relabelled.output, "ran"), 0) << relabelled.output;
  box.write("version.txt", "tidepile-versioned 1.2\ncode sha256:bbbb\n");
  const auto recoded = box.tidepile("run" + args);
  EXPECT_EQ(count(recoded.output, "ran"), 1) << recoded.output;  // a (its output is the same: b stays cached)
  EXPECT_NE(recoded.output.find("code changed (tidepile-versioned 1.1 -> tidepile-versioned 1.2)"), std::string::npos)
      << recoded.output;  // the entry a had was built under the label 1.1
  box.write("version.txt", "tidepile-versioned 1.2\ncode sha256:cccc\n");
  const auto same_label = box.tidepile("run" + args + " -n");
  EXPECT_NE(same_label.output.find("code changed (tidepile-versioned 1.2 -> tidepile-versioned 1.2, same label, other "
                                   "code)"),
            std::string::npos)
      << same_label.output;
}

// Issue 29, item 4: the cache key follows each stage's own code. An edit to a library source,
// rebuilt, reruns the stage built from it (and what its changed output feeds), not the stages that
// do not link it; undone and rebuilt, the bytes are the first build's and its entries serve again.
TEST(Runner, ALibraryEditRerunsExactlyTheStagesBuiltFromIt) {
  Sandbox box("code-edit");
  const auto rebuild = [](const std::string& offset) {
    tidepile::write_text_file(TIDEPILE_CODELIB_SOURCE, "double codelib_offset() { return " + offset + "; }\n");
    return run_process(std::string(TIDEPILE_CMAKE_COMMAND) + " --build " + TIDEPILE_BUILD_DIR +
                       " --target tidepile-codestage");
  };
  ASSERT_EQ(rebuild("0.0").exit_code, 0);
  box.write("wf.yaml",
            "version: 1\nstages:\n  edited: {run: codestage, params: {value: 1}}\n"
            "  downstream: {run: teststage, params: {value: 10}, inputs: {a: edited}}\n"
            "  other: {run: teststage, params: {value: 100}}\n");
  const auto first = box.tidepile("run wf.yaml");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(count(first.output, "ran"), 3) << first.output;
  const auto built = rebuild("0.5");
  ASSERT_EQ(built.exit_code, 0) << built.output;
  const auto edited = box.tidepile("run wf.yaml");
  ASSERT_EQ(edited.exit_code, 0) << edited.output;
  EXPECT_EQ(count(edited.output, "ran"), 2) << edited.output;     // edited, and downstream for its input
  EXPECT_EQ(count(edited.output, "cached"), 1) << edited.output;  // other: built without the library
  EXPECT_DOUBLE_EQ(box.value("edited/edited.h5"), 1.5);
  EXPECT_DOUBLE_EQ(box.value("downstream/downstream.h5"), 11.5);
  ASSERT_EQ(rebuild("0.0").exit_code, 0);
  const auto undone = box.tidepile("run wf.yaml");
  ASSERT_EQ(undone.exit_code, 0) << undone.output;
  EXPECT_EQ(count(undone.output, "ran"), 0) << undone.output;
  EXPECT_DOUBLE_EQ(box.value("edited/edited.h5"), 1.0);
}

// {gather: p} passes every instance of p to one stage: the sum sees 1 + 2 + 3.
TEST(Runner, GatherPassesEveryInstanceOnce) {
  Sandbox box("gather");
  box.write("wf.yaml", R"(version: 1
matrix:
  v: [1, 2, 3]
stages:
  p: {run: teststage, params: {value: "${v}"}}
  sum: {run: teststage, params: {value: 0}, inputs: {g: {gather: p}}}
)");
  const auto r = box.tidepile("run wf.yaml -j 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(count(r.output, "ran"), 4) << r.output;
  EXPECT_DOUBLE_EQ(box.value("sum/sum.h5"), 6.0);
}

// On the command line a gathered input takes NAME[tag]=PATH or a repeated NAME=PATH; a tag on an
// input that does not gather is refused with exit 2.
TEST(Runner, GatheredInputsOnTheCommandLine) {
  Sandbox box("gather-cli");
  const std::string stage = bin("tidepile-teststage");
  ASSERT_EQ(run_process("cd " + box.dir.string() + " && " + stage + " --quiet --set value=2 --out two.h5").exit_code,
            0);
  const auto r = run_process("cd " + box.dir.string() + " && " + stage +
                             " --in 'g[v=a]=two.h5' --in g=two.h5 --in g=two.h5 --out sum.h5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("gathered: 3"), std::string::npos) << r.output;
  EXPECT_DOUBLE_EQ(tidepile::artifact::Reader(box.dir / "sum.h5").scalar("/value"), 7.0);
  const auto bad = run_process("cd " + box.dir.string() + " && " + stage + " --in 'a[v=1]=two.h5' --out bad.h5");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("g[tag]"), std::string::npos) << bad.output;
}

namespace {
/// Stand-ins for sbatch, squeue and scancel: sbatch runs the job script in the background and
/// keeps a marker while it runs (what squeue reports); every sbatch command line is logged.
/// `scancel_body` is the stand-in scancel's script (by default it does nothing).
void write_fake_slurm(const Sandbox& box, const std::string& scancel_body = "exit 0\n") {
  fs::create_directories(box.dir / "slurm");
  box.write("slurm/sbatch",
            "#!/bin/sh\necho \"$@\" >> \"$FAKE_SLURM/sbatch.log\"\nfor a in \"$@\"; do script=$a; done\n"
            "id=$$\ntouch \"$FAKE_SLURM/queued.$id\"\n"
            "(sh \"$script\" > /dev/null 2>&1; rm -f \"$FAKE_SLURM/queued.$id\") > /dev/null 2>&1 &\necho \"$id\"\n");
  box.write("slurm/squeue",
            "#!/bin/sh\nfor a in \"$@\"; do case $a in --jobs=*) ids=$(echo ${a#--jobs=} | tr , ' ');; esac; done\n"
            "for id in $ids; do [ -e \"$FAKE_SLURM/queued.$id\" ] && echo \"$id|RUNNING\"; done\nexit 0\n");
  box.write("slurm/scancel", "#!/bin/sh\n" + scancel_body);
  for (const char* tool : {"sbatch", "squeue", "scancel"})
    fs::permissions(box.dir / "slurm" / tool, fs::perms::owner_all, fs::perm_options::add);
}
}  // namespace

// --executor slurm: each stage run is a batch job (here the stand-in tools); the results, the
// cache and a failed job's report are the same as with local processes.
TEST(Runner, SlurmExecutorRunsEachStageAsABatchJob) {
  Sandbox box("slurm");
  write_fake_slurm(box);
  box.write("wf.yaml", std::string(chain) + "  e: {run: teststage, params: {fail: true}}\n");
  const std::string env =
      "FAKE_SLURM=" + (box.dir / "slurm").string() + " PATH=" + (box.dir / "slurm").string() + ":$PATH ";
  const auto r = run_process("cd " + box.dir.string() + " && " + env + bin("tidepile") +
                             " run wf.yaml -j 2 --executor slurm --poll 0.05 --sbatch-arg=--partition=test");
  EXPECT_EQ(r.exit_code, 1) << r.output;  // e failed
  EXPECT_EQ(count(r.output, "ran"), 4) << r.output;
  EXPECT_EQ(count(r.output, "failed"), 1) << r.output;
  EXPECT_DOUBLE_EQ(box.value("c/c.h5"), 111.0);
  std::ifstream log(box.dir / "slurm/sbatch.log");
  const std::string submitted((std::istreambuf_iterator<char>(log)), {});
  EXPECT_EQ(std::count(submitted.begin(), submitted.end(), '\n'), 5) << submitted;
  EXPECT_NE(submitted.find("--parsable --partition=test"), std::string::npos) << submitted;
  EXPECT_EQ(count(box.tidepile("run wf.yaml").output, "cached"), 4);
}

// A job that ends by itself between the runner's last look and its scancel is kept: the
// stand-in scancel lets the job finish (it waits for it) instead of killing it, as a real one
// does when the job ended first; the runner reads the job's status file once the cancelled jobs
// have stopped.
TEST(Runner, ASlurmJobThatEndsAsItIsCancelledIsKept) {
  Sandbox box("slurm-race");
  write_fake_slurm(box,
                   "for id in \"$@\"; do for i in $(seq 400); do [ -e \"$FAKE_SLURM/queued.$id\" ] || break; "
                   "sleep 0.05; done; done\n");
  box.write("wf.yaml", "version: 1\nstages:\n  a: {run: teststage, params: {value: 2, sleep_s: 1.5}}\n");
  const std::string env =
      "FAKE_SLURM=" + (box.dir / "slurm").string() + " PATH=" + (box.dir / "slurm").string() + ":$PATH ";
  const auto stopped = run_process(
      "cd " + box.dir.string() + "; " + env + bin("tidepile") +
      " run wf.yaml --executor slurm --poll 0.05 2>&1 & pid=$!; for i in $(seq 400); do ls slurm/queued.* >/dev/null "
      "2>&1 && break; sleep 0.05; done; sleep 0.3; kill -TERM $pid; wait $pid; echo rc=$?");
  EXPECT_NE(stopped.output.find("rc=130"), std::string::npos) << stopped.output;
  EXPECT_NE(stopped.output.find("ran a as the run was stopped"), std::string::npos) << stopped.output;
  const auto again = box.tidepile("run wf.yaml");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(count(again.output, "cached"), 1) << again.output;
}
