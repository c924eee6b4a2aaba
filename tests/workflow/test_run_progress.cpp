// The runner's live progress (issue 30, item 4): its ETA from the stages' own, and the latest
// progress line read back from a stage's log.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "tidepile/workflow/run_progress.hpp"

using namespace tidepile;
using namespace tidepile::workflow;

namespace {

RunningStage stage_with_eta(double eta_s, double age_s = 0) {
  RunningStage r;
  r.latest = ProgressLine{"s", 50, 1, 2, 10, eta_s};
  r.latest_age_s = age_s;
  return r;
}

}  // namespace

// Two slots: stages with 10 s and 4 s left, and 20 s of waiting stages. The slots share 34 s of
// work (17 s each), longer than the longest stage; with 2 s of waiting the longest stage decides.
TEST(RunProgress, TheRunsEtaIsTheWorkLeftOverTheSlotsOrTheLongestStage) {
  RunSnapshot s;
  s.slots = 2;
  s.running = {stage_with_eta(10), stage_with_eta(4)};
  s.waiting = 3;
  s.waiting_s = 20;
  EXPECT_DOUBLE_EQ(s.eta_s(), 17);
  EXPECT_TRUE(s.complete());
  s.waiting_s = 2;
  EXPECT_DOUBLE_EQ(s.eta_s(), 10);
  EXPECT_EQ(s.eta_text(), "ETA 10s");
  s.waiting_unknown = 1;  // a stage never run here: what is known is a lower bound
  EXPECT_FALSE(s.complete());
  EXPECT_EQ(s.eta_text(), "ETA >= 10s");
}

// A stage's ETA counts down from when it said it (its log's last change); with no progress line,
// its recorded run time less what has passed, and nothing once that has passed.
TEST(RunProgress, AStagesRemainingTimeFromItsOwnEtaOrItsRecord) {
  EXPECT_DOUBLE_EQ(stage_with_eta(30, 12).remaining_s(), 18);
  EXPECT_DOUBLE_EQ(stage_with_eta(5, 12).remaining_s(), 0);
  RunningStage quiet;
  quiet.expected_s = 60;
  quiet.elapsed_s = 45;
  EXPECT_DOUBLE_EQ(quiet.remaining_s(), 15);
  quiet.elapsed_s = 75;
  EXPECT_TRUE(std::isnan(quiet.remaining_s()));
  RunSnapshot s;
  s.running = {quiet};
  EXPECT_EQ(s.eta_text(), "ETA ?");
}

// The last whole progress line of a log, among other lines, however long the log.
TEST(RunProgress, TheLatestProgressLineOfALog) {
  const auto log = std::filesystem::temp_directory_path() / ("tidepile-progress-" + std::to_string(::getpid()));
  {
    std::ofstream out(log);
    out << "[info] tidepile-local:  10.0%  simulated 1 of 10 s  wall 1s  ETA 9s\n";
    for (int i = 0; i < 500; ++i) out << "[info] a line about something else entirely, number " << i << "\n";
    out << "[info] tidepile-local:  42.5%  simulated 4.25 of 10 s  wall 1m00s  ETA 1m21s\n";
    out << "[warn] and one more after it\n";
  }
  const auto latest = latest_progress(log);
  ASSERT_TRUE(latest);
  EXPECT_DOUBLE_EQ(latest->percent, 42.5);
  EXPECT_DOUBLE_EQ(latest->eta_s, 81);
  EXPECT_LT(seconds_since_written(log), 60);
  std::filesystem::remove(log);
  EXPECT_FALSE(latest_progress(log));
}
