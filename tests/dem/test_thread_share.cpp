// The engine's thread shares (libs/dem/src/engine_state.hpp, ThreadShare): for any thread count the
// shares of a pass must cover every pair block exactly once, in order, and split the work evenly
// up to one block. A gap would leave grains unkicked, an overlap would kick them twice; either
// shows up elsewhere only as a wrong trajectory, so the rule is checked here on its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "engine_state.hpp"
#include "tidepile/core/rng.hpp"
#include "tidepile/dem/particles.hpp"

using tidepile::dem::detail::PairList;
using tidepile::dem::detail::thread_share;
using tidepile::dem::detail::ThreadShare;

namespace {

/// A pair list with only the block bookkeeping thread_share reads: block b has moving[b] moving
/// particles and pairs[b] listed pairs.
PairList blocks_with(const std::vector<std::size_t>& moving, const std::vector<std::size_t>& pairs) {
  PairList list;
  list.block_moving_start.assign(1, 0);
  list.block_work_prefix.assign(1, 0);
  for (std::size_t b = 0; b < moving.size(); ++b) {
    list.block_moving_start.push_back(list.block_moving_start.back() + moving[b]);
    list.block_work_prefix.push_back(list.block_work_prefix.back() + moving[b] + pairs[b]);
  }
  return list;
}

std::size_t work_of(const PairList& list, const ThreadShare& share) {
  return list.block_work_prefix[share.end_block] - list.block_work_prefix[share.first_block];
}

std::size_t largest_block_work(const PairList& list) {
  std::size_t largest = 0;
  for (std::size_t b = 0; b + 1 < list.block_work_prefix.size(); ++b)
    largest = std::max(largest, list.block_work_prefix[b + 1] - list.block_work_prefix[b]);
  return largest;
}

/// Every property a pass relies on, for T threads.
void expect_shares_tile_and_balance(const PairList& list, int threads) {
  const std::size_t blocks = list.block_work_prefix.size() - 1;
  const std::size_t total = list.block_work_prefix.back();
  std::size_t next_block = 0;
  for (int t = 0; t < threads; ++t) {
    const ThreadShare share = thread_share(list, t, threads);
    EXPECT_EQ(share.first_block, next_block) << "thread " << t << " of " << threads;
    EXPECT_LE(share.first_block, share.end_block) << "thread " << t << " of " << threads;
    EXPECT_EQ(share.first_moving, list.block_moving_start[share.first_block]);
    EXPECT_EQ(share.end_moving, list.block_moving_start[share.end_block]);
    // each boundary is the one nearest t/T of the work: off by at most half a block each side
    EXPECT_LE(work_of(list, share), total / static_cast<std::size_t>(threads) + largest_block_work(list) + 1)
        << "thread " << t << " of " << threads;
    next_block = share.end_block;
  }
  EXPECT_EQ(next_block, blocks) << threads << " threads leave blocks without a thread";
  EXPECT_EQ(thread_share(list, threads - 1, threads).end_moving, list.block_moving_start.back());
}

}  // namespace

TEST(ThreadShare, EqualBlocksSplitEvenly) {
  const PairList list = blocks_with(std::vector<std::size_t>(8, 200), std::vector<std::size_t>(8, 1000));
  for (int threads : {1, 2, 4, 8}) {
    for (int t = 0; t < threads; ++t) {
      const ThreadShare share = thread_share(list, t, threads);
      EXPECT_EQ(share.end_block - share.first_block, static_cast<std::size_t>(8 / threads));
      EXPECT_EQ(share.first_moving, static_cast<std::size_t>(t * (8 / threads) * 200));
    }
  }
}

// The local stage's pile: the blocks that hold its base carry more pairs than those at its top.
// Block work 3200, 1200, 800, 800 (of 6000): an equal count of blocks would give the first thread
// 4400; the boundary nearest half the work (3000) is after the first block, which gives 3200 and 2800.
TEST(ThreadShare, UnequalBlocksMoveTheBoundaryToHalfTheWork) {
  const PairList list = blocks_with({200, 200, 200, 200}, {3000, 1000, 600, 600});
  const ThreadShare first = thread_share(list, 0, 2);
  const ThreadShare second = thread_share(list, 1, 2);
  EXPECT_EQ(first.first_block, 0u);
  EXPECT_EQ(first.end_block, 1u);
  EXPECT_EQ(second.first_block, 1u);
  EXPECT_EQ(second.end_block, 4u);
  EXPECT_EQ(work_of(list, first), 3200u);
  EXPECT_EQ(work_of(list, second), 2800u);
}

TEST(ThreadShare, AnyThreadCountTilesRandomBlocks) {
  tidepile::Rng rng(20261218);
  for (int scene = 0; scene < 200; ++scene) {
    const auto blocks = static_cast<std::size_t>(2 + rng.next() % 15);
    std::vector<std::size_t> moving(blocks), pairs(blocks);
    for (std::size_t b = 0; b < blocks; ++b) {
      moving[b] = rng.next() % 4 == 0 ? 0 : 1 + rng.next() % 300;  // some blocks empty
      pairs[b] = moving[b] == 0 ? 0 : rng.next() % 4000;
    }
    const PairList list = blocks_with(moving, pairs);
    for (int threads = 1; threads <= 8; ++threads) expect_shares_tile_and_balance(list, threads);
    if (HasFailure()) FAIL() << "scene " << scene << " with " << blocks << " blocks";
  }
}

// More threads than blocks: the extra threads get empty shares, never a block twice.
TEST(ThreadShare, MoreThreadsThanBlocksLeavesSomeIdle) {
  const PairList list = blocks_with({100, 100}, {500, 500});
  expect_shares_tile_and_balance(list, 8);
  std::size_t busy = 0;
  for (int t = 0; t < 8; ++t) {
    const ThreadShare share = thread_share(list, t, 8);
    busy += share.end_block > share.first_block ? 1 : 0;
  }
  EXPECT_EQ(busy, 2u);
}

namespace {

using tidepile::Vec3;

/// A heap of moving grains on a floor of fixed ones, in random order: a cone, as the local stage's pile.
constexpr double heap_radius_m = 0.0146;  ///< every sphere of random_heap

tidepile::dem::Particles random_heap(std::size_t moving, std::size_t fixed) {
  tidepile::Rng rng(20261222);
  tidepile::dem::Particles p;
  for (std::size_t k = 0; k < moving + fixed; ++k) {
    const bool is_fixed = rng.uniform01() < static_cast<double>(fixed) / static_cast<double>(moving + fixed);
    const double r = 0.3 * std::sqrt(rng.uniform01()), phi = rng.uniform(0, 6.283185307179586);
    const double z = is_fixed ? 0.0 : rng.uniform(0.015, 0.015 + 0.6 * (0.3 - r));
    p.add(static_cast<std::int64_t>(k), Vec3(r * std::cos(phi), r * std::sin(phi), z), heap_radius_m, 0.03, 0,
          is_fixed);
  }
  return p;
}

struct Box {
  Vec3 low = Vec3::Constant(1e300), high = Vec3::Constant(-1e300);
  void add(const Vec3& x) { low = low.cwiseMin(x), high = high.cwiseMax(x); }
  /// Whether a plane normal to an axis separates the two (touching faces allowed).
  [[nodiscard]] bool separated_from(const Box& o) const {
    for (int a = 0; a < 3; ++a) {
      if (high[a] <= o.low[a] || o.high[a] <= low[a]) return true;
    }
    return false;
  }
};

}  // namespace

// engine_order (libs/dem/src/particles.cpp) must make every pair block a compact region, and each
// half of the blocks (a thread's share on two threads) one too: then only the grains along a cut
// have pairs in another block. Checked as the bisection's defining property: the bounding boxes
// of any two blocks, and of the two halves, are separated by a plane normal to an axis. Blocks cut
// from a Morton curve or the release order are not (the Z-curve jumps across the heap).
TEST(EngineOrder, EveryPairBlockIsOneCellOfABisection) {
  const tidepile::dem::Particles heap = random_heap(1683, 600);
  const std::vector<std::size_t> order = tidepile::dem::engine_order(heap);
  ASSERT_EQ(order.size(), heap.size());
  std::vector<std::size_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k) << "not a permutation";
  std::size_t m = 0;
  while (m < order.size() && heap.fixed[order[m]] == 0) ++m;
  for (std::size_t k = m; k < order.size(); ++k) ASSERT_EQ(heap.fixed[order[k]], 1) << "moving grains first";

  const std::size_t blocks = tidepile::dem::detail::pair_block_count(m);
  ASSERT_EQ(blocks, 8u);
  std::vector<Box> block_box(blocks), half_box(2);
  for (std::size_t rank = 0; rank < m; ++rank) {
    const std::size_t b = rank * blocks / m;  // block b holds the ranks [b·m/blocks, (b+1)·m/blocks)
    block_box[b].add(heap.position_m[order[rank]]);
    half_box[2 * b / blocks].add(heap.position_m[order[rank]]);
  }
  for (std::size_t a = 0; a < blocks; ++a) {
    for (std::size_t b = a + 1; b < blocks; ++b)
      EXPECT_TRUE(block_box[a].separated_from(block_box[b])) << "blocks " << a << " and " << b << " interpenetrate";
  }
  EXPECT_TRUE(half_box[0].separated_from(half_box[1]));
}

// On two threads the first thread's rows read the grains of the second half that lie within reach
// across the cut between the halves, and every step those grains' cache lines go from core to core
// and back. engine_order puts them first in each of their blocks, on as few lines as they fill, not
// spread among the grains no pair across the cut reads. Checked against the geometry alone: in each
// block of the upper half, every grain within contact-plus-skin reach of a lower-half grain comes
// before every grain farther than three radii from the plane between the halves.
TEST(EngineOrder, GrainsInReachAcrossTheCutLeadTheirBlocks) {
  const tidepile::dem::Particles heap = random_heap(1683, 600);
  const std::vector<std::size_t> order = tidepile::dem::engine_order(heap);
  std::size_t m = 0;
  while (m < order.size() && heap.fixed[order[m]] == 0) ++m;
  const std::size_t blocks = tidepile::dem::detail::pair_block_count(m);
  const std::size_t upper_first = blocks / 2 * m / blocks;  // the first rank of block blocks / 2
  std::vector<Box> half_box(2);
  for (std::size_t rank = 0; rank < m; ++rank) half_box[rank < upper_first ? 0 : 1].add(heap.position_m[order[rank]]);
  int axis = 0;  // the cut: a plane normal to the axis that separates the halves' boxes
  while (axis < 3 && half_box[0].high[axis] > half_box[1].low[axis]) ++axis;
  ASSERT_LT(axis, 3) << "the halves are not separated along an axis";
  const double radius_m = heap_radius_m, skin_m = 0.5 * radius_m;
  const auto position = [&](std::size_t rank) -> const Vec3& { return heap.position_m[order[rank]]; };
  std::size_t blocks_with_both = 0;
  for (std::size_t b = blocks / 2; b < blocks; ++b) {
    std::ptrdiff_t last_in_reach = -1, first_far = static_cast<std::ptrdiff_t>(m);
    for (std::size_t rank = b * m / blocks; rank < (b + 1) * m / blocks; ++rank) {
      bool in_reach = false;
      for (std::size_t lower = 0; lower < upper_first && !in_reach; ++lower)
        in_reach = (position(rank) - position(lower)).norm() < 2 * radius_m + skin_m;
      const bool far = position(rank)[axis] - half_box[0].high[axis] > 3 * radius_m;
      if (in_reach) last_in_reach = static_cast<std::ptrdiff_t>(rank);
      if (far) first_far = std::min(first_far, static_cast<std::ptrdiff_t>(rank));
    }
    if (last_in_reach >= 0 && first_far < static_cast<std::ptrdiff_t>(m)) ++blocks_with_both;
    EXPECT_LT(last_in_reach, first_far) << "block " << b;
  }
  EXPECT_GT(blocks_with_both, 0u) << "no block has grains of both kinds: the check would pass on any order";
}

namespace {

/// A random half list over n particles (about one in four fixed) in `blocks` blocks of equal moving
/// counts, with the block bookkeeping thread_share and make_kick_order read.
struct RandomRows {
  PairList list;
  tidepile::dem::detail::WallList walls;
  std::vector<int> moving;
  std::vector<char> fixed;
};
RandomRows random_rows(std::size_t n, std::size_t blocks, tidepile::Rng& rng) {
  RandomRows r;
  r.fixed.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.fixed[i] = rng.next() % 4 == 0 ? 1 : 0;
    if (!r.fixed[i]) r.moving.push_back(static_cast<int>(i));
  }
  PairList& list = r.list;
  const std::size_t m = r.moving.size();
  list.block_start.assign(1, 0);
  list.block_moving_start.assign(1, 0);
  for (std::size_t b = 1; b < blocks; ++b) {
    list.block_start.push_back(r.moving[b * m / blocks]);
    list.block_moving_start.push_back(b * m / blocks);
  }
  list.block_start.push_back(static_cast<int>(n));
  list.block_moving_start.push_back(m);
  for (std::size_t i = 0; i < n; ++i) {  // partners j > i, ascending, mostly near i (a sorted scene)
    for (std::size_t j = i + 1; j < n && j < i + 80; ++j)
      if (rng.next() % 16 == 0 && !(r.fixed[i] && r.fixed[j])) list.partner.push_back(static_cast<int>(j));
    list.row_start.push_back(static_cast<int>(list.partner.size()));
  }
  for (int wall = 0; wall < 3; ++wall) {  // each wall: some moving grains, ascending
    for (const int i : r.moving)
      if (rng.next() % 8 == 0) r.walls.particle.push_back(i);
    r.walls.wall_start.push_back(static_cast<int>(r.walls.particle.size()));
  }
  list.block_work_prefix.assign(1, 0);
  for (std::size_t b = 0; b < blocks; ++b) {
    const auto first = static_cast<std::size_t>(list.block_start[b]),
               end = static_cast<std::size_t>(list.block_start[b + 1]);
    list.block_work_prefix.push_back(list.block_work_prefix.back() +
                                     static_cast<std::size_t>(list.row_start[end] - list.row_start[first]) +
                                     list.block_moving_start[b + 1] - list.block_moving_start[b]);
  }
  return r;
}

}  // namespace

// The merged region's hand-off (libs/dem/src/simulation.cpp, forces_then_kicks) kicks a thread's
// independent grains while the lower threads' rows still run: a grain those rows read (a partner
// across the share boundary) kicked then would change under them, a race that no trajectory test
// reliably catches. So the order is checked against the rows themselves: each share lists exactly
// its moving grains, and every moving partner of a lower thread's row is in the waiting part, with
// its neighbours in index (which may share its cache line); thread 0 waits for nothing. Each part
// carries the wall candidates of its grains, which must come after their pair sums.
TEST(KickOrder, EveryGrainALowerThreadReadsWaits) {
  tidepile::Rng rng(20261222);
  for (int scene = 0; scene < 20; ++scene) {
    const RandomRows r = random_rows(400 + rng.next() % 800, 2 + rng.next() % 15, rng);
    for (int threads = 1; threads <= 6; ++threads) {
      const auto order = tidepile::dem::detail::make_kick_order(r.list, r.walls, r.moving, threads, 7);
      ASSERT_EQ(order.threads, threads);
      ASSERT_EQ(order.grains.size(), r.moving.size());
      std::vector<int> owner(r.fixed.size(), -1), waits(r.fixed.size(), 0);
      for (int t = 0; t < threads; ++t) {
        const ThreadShare share = thread_share(r.list, t, threads);
        const auto [independent_part, dependent_part] = order.of_share(share, t);
        const std::span<const int> independent = independent_part.grains, dependent = dependent_part.grains;
        std::vector<int> listed(independent.begin(), independent.end());
        listed.insert(listed.end(), dependent.begin(), dependent.end());
        // each part's wall candidates: exactly those of its grains, in the wall list's order
        for (const auto& part : {independent_part, dependent_part}) {
          std::vector<int> expected;
          for (std::size_t k = 0; k < r.walls.particle.size(); ++k)
            if (std::find(part.grains.begin(), part.grains.end(), r.walls.particle[k]) != part.grains.end())
              expected.push_back(static_cast<int>(k));
          EXPECT_EQ(std::vector<int>(part.walls.begin(), part.walls.end()), expected) << "thread " << t;
        }
        std::sort(listed.begin(), listed.end());
        const std::vector<int> own(r.moving.begin() + static_cast<std::ptrdiff_t>(share.first_moving),
                                   r.moving.begin() + static_cast<std::ptrdiff_t>(share.end_moving));
        ASSERT_EQ(listed, own) << "thread " << t << " of " << threads;
        for (const int i : own) owner[static_cast<std::size_t>(i)] = t;
        for (const int i : dependent) waits[static_cast<std::size_t>(i)] = 1;
        if (t == 0) {
          EXPECT_TRUE(dependent.empty());
        }
      }
      for (int u = 0; u < threads; ++u) {
        const ThreadShare share = thread_share(r.list, u, threads);
        for (auto p = static_cast<std::size_t>(r.list.block_start[share.first_block]);
             p < static_cast<std::size_t>(r.list.block_start[share.end_block]); ++p)
          for (auto k = r.list.row_start[p]; k < r.list.row_start[p + 1]; ++k) {
            const auto q = static_cast<std::size_t>(r.list.partner[static_cast<std::size_t>(k)]);
            if (owner[q] <= u) continue;
            for (std::size_t j = std::max<std::size_t>(q, 2) - 2; j <= q + 2 && j < owner.size(); ++j) {
              if (owner[j] == owner[q]) {
                EXPECT_TRUE(waits[j]) << "grain " << j << ", near partner " << q << " of row " << p;
              }
            }
          }
      }
      if (HasFailure()) FAIL() << "scene " << scene << ", " << threads << " threads";
    }
  }
}
