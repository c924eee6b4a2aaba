// dem::ThreadGovernor against a model machine whose cost per step for each team is given: it must
// end on the cheaper team, spend only a few per cent of the steps on the dearer one, and follow a
// change of load (issue 30: two threads ran 4 to 21 times slower than one on shared cores).
#include <gtest/gtest.h>

#include "tidepile/dem/thread_governor.hpp"

using tidepile::dem::ThreadGovernor;

namespace {

struct Model {
  double one_s_per_step, team_s_per_step;
};

/// Runs `steps` steps in the governor's chunks on `machine`; returns the wall time, and adds the
/// steps run on the dearer team to `dear_steps`.
double run(ThreadGovernor& g, const Model& machine, std::int64_t steps, std::int64_t& dear_steps) {
  const bool team_dearer = machine.team_s_per_step > machine.one_s_per_step;
  double wall = 0;
  for (std::int64_t done = 0; done < steps;) {
    const auto chunk = g.next(steps - done);
    EXPECT_GE(chunk.steps, 1);
    EXPECT_LE(chunk.steps, steps - done);
    const double cost = chunk.team == 1 ? machine.one_s_per_step : machine.team_s_per_step;
    g.record(chunk, cost * static_cast<double>(chunk.steps));
    wall += cost * static_cast<double>(chunk.steps);
    if ((chunk.team == 1) != team_dearer) dear_steps += chunk.steps;
    done += chunk.steps;
  }
  return wall;
}

}  // namespace

TEST(ThreadGovernor, SharedCoresEndOnOneThreadAtAFewPerCentOfCost) {
  ThreadGovernor g(2);
  const Model shared{1e-4, 4e-4};  // two threads 4x slower than one, as measured under load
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
  run(g, {1e-4, 4e-4}, 100000, dear);  // loaded
  EXPECT_EQ(g.chosen_team(), 1);
  run(g, {1e-4, 0.3e-4}, 400000, dear);  // the other work ended: the probes find the team faster
  EXPECT_EQ(g.chosen_team(), 4);
  run(g, {1e-4, 5e-4}, 200000, dear);  // loaded again
  EXPECT_EQ(g.chosen_team(), 1);
}

TEST(ThreadGovernor, OneThreadOrOneStepIsRunAsAsked) {
  ThreadGovernor g(1);
  const auto chunk = g.next(12345);
  EXPECT_EQ(chunk.team, 1);
  EXPECT_EQ(chunk.steps, 12345);
  ThreadGovernor two(2);
  EXPECT_EQ(two.next(1).steps, 1);
}
