// dem::ThreadGovernor against a model machine whose cost per step for each team, and the share of
// its cores the team gets, are given: it must end on the cheaper team, spend only a few per cent of
// the steps on the dearer one, and follow a change of load (issue 30: two threads ran 4 to 21 times
// slower than one on shared cores).
#include <gtest/gtest.h>

#include "tidepile/dem/thread_governor.hpp"

using tidepile::dem::ThreadGovernor;

namespace {

struct Model {
  double one_s_per_step, team_s_per_step;
  double team_availability = 1.0;  ///< CPU time / (wall x team) of a team chunk: 1 on free cores
  double idle_cpus_on_one = NAN;   ///< processors idle while one thread runs (NaN: not known)
};

/// Runs `steps` steps in the governor's chunks on `machine`; returns the wall time, and adds the
/// steps run on the dearer team to `dear_steps`.
double run(ThreadGovernor& g, const Model& machine, std::int64_t steps, std::int64_t& dear_steps) {
  const bool team_dearer = machine.team_s_per_step > machine.one_s_per_step;
  double wall = 0;
  for (std::int64_t done = 0; done < steps;) {
    const auto chunk = g.next(steps - done);
    EXPECT_GE(chunk.steps, 1);
    EXPECT_LE(chunk.untimed_steps + chunk.steps, steps - done);
    const double cost = chunk.team == 1 ? machine.one_s_per_step : machine.team_s_per_step;
    const double wall_s = cost * static_cast<double>(chunk.steps);
    g.record(chunk, wall_s, chunk.team == 1 ? wall_s : wall_s * chunk.team * machine.team_availability,
             chunk.team == 1 ? machine.idle_cpus_on_one : NAN);
    const std::int64_t all = chunk.untimed_steps + chunk.steps;
    wall += cost * static_cast<double>(all);
    if ((chunk.team == 1) != team_dearer) dear_steps += all;
    done += all;
  }
  return wall;
}

}  // namespace

TEST(ThreadGovernor, SharedCoresEndOnOneThreadAtAFewPerCentOfCost) {
  ThreadGovernor g(2);
  const Model shared{1e-4, 4e-4, 0.5};  // two threads 4x slower than one, as measured under load
  std::int64_t dear = 0;
  const std::int64_t steps = 200000;  // 20 s of one thread
  const double wall = run(g, shared, steps, dear);
  EXPECT_EQ(g.chosen_team(), 1);
  EXPECT_LT(static_cast<double>(dear) / steps, 0.02) << dear;
  EXPECT_LT(wall, 1.08 * steps * shared.one_s_per_step);
}

TEST(ThreadGovernor, DedicatedCoresKeepTheFullTeam) {
  ThreadGovernor g(2);
  const Model dedicated{1e-4, 0.55e-4};
  std::int64_t dear = 0;
  const std::int64_t steps = 400000;
  const double wall = run(g, dedicated, steps, dear);
  EXPECT_EQ(g.chosen_team(), 2);
  EXPECT_LT(static_cast<double>(dear) / steps, 0.01) << dear;
  EXPECT_LT(wall, 1.02 * steps * dedicated.team_s_per_step);
}

TEST(ThreadGovernor, FollowsTheLoadWhenItChanges) {
  ThreadGovernor g(4);
  std::int64_t dear = 0;
  run(g, {1e-4, 4e-4, 0.4}, 100000, dear);  // loaded
  EXPECT_EQ(g.chosen_team(), 1);
  run(g, {1e-4, 0.3e-4}, 400000, dear);  // the other work ended: the probes find the team faster
  EXPECT_EQ(g.chosen_team(), 4);
  run(g, {1e-4, 5e-4, 0.3}, 200000, dear);  // loaded again
  EXPECT_EQ(g.chosen_team(), 1);
}

// On shared cores a team's wall time is noise (fast while both threads happen to run, very slow
// when one waits for the other): the team's low availability decides, not a lucky fast chunk.
TEST(ThreadGovernor, ATeamOffItsCoresGivesWayWhateverItsWallTime) {
  ThreadGovernor g(2);
  std::int64_t dear = 0;
  const Model lucky{1e-4, 0.6e-4, 0.6};  // faster than one thread in these chunks, yet off its cores
  run(g, lucky, 200000, dear);
  EXPECT_EQ(g.chosen_team(), 1);
}

// With passive waits (OMP_WAIT_POLICY=passive) a waiting thread sleeps: a team uses less than its
// cores on free cores too, and only the wall times decide.
TEST(ThreadGovernor, WithPassiveWaitsOnlyTheWallTimeDecides) {
  ThreadGovernor g(2, false);
  std::int64_t dear = 0;
  const double wall = run(g, {1e-4, 0.55e-4, 0.6}, 400000, dear);
  EXPECT_EQ(g.chosen_team(), 2);
  EXPECT_LT(wall, 1.02 * 400000 * 0.55e-4);
}

// Where the idle processors can be told, a team that was off its cores is not tried again while
// none stands idle (on cores shared with a CPU hog one team step cost 60 one-thread steps, so even
// short probes cost 20 %), and it comes back as soon as its cores are free.
TEST(ThreadGovernor, TheIdleProcessorsBringTheTeamBackWithoutTrials) {
  ThreadGovernor g(2);
  std::int64_t dear = 0;
  const std::int64_t steps = 200000;
  const Model hogged{1e-4, 60e-4, 0.1, 0.0};
  const double wall = run(g, hogged, steps, dear);
  EXPECT_EQ(g.chosen_team(), 1);
  EXPECT_LE(dear, 16) << "only the first chunk, before anything was measured";
  EXPECT_LT(wall, 1.02 * steps * hogged.one_s_per_step);
  std::int64_t one_steps_after = 0;
  run(g, {1e-4, 0.55e-4, 1.0, 1.0}, 100000, one_steps_after);  // the hogs ended
  EXPECT_EQ(g.chosen_team(), 2);
  EXPECT_LT(one_steps_after, 2000) << "back on the team within a few chunks";
}

TEST(ThreadGovernor, OneThreadOrOneStepIsRunAsAsked) {
  ThreadGovernor g(1);
  const auto chunk = g.next(12345);
  EXPECT_EQ(chunk.team, 1);
  EXPECT_EQ(chunk.steps, 12345);
  ThreadGovernor two(2);
  EXPECT_EQ(two.next(1).steps, 1);
}
