// Linked cells + half Verlet list with skin (docs/physics.md §Neighbours). O(N) memory: the
// cell grid is capped at a few cells per particle.
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>

#include "engine_state.hpp"
#include "tidepile/core/error.hpp"

namespace tidepile::dem::detail {
namespace {

struct CellGrid {
  std::array<int, 3> count{1, 1, 1};
  std::array<bool, 3> periodic{false, false, false};
  Vec3 lo = Vec3::Zero();
  Vec3 inv_width = Vec3::Zero();
  std::vector<int> cell_start;
  std::vector<int> cell_particles;

  [[nodiscard]] int axis_cell(const Vec3& x, int axis) const {
    const int c = static_cast<int>(std::floor((x[axis] - lo[axis]) * inv_width[axis]));
    return std::clamp(c, 0, count[axis] - 1);
  }
  [[nodiscard]] int index(int cx, int cy, int cz) const { return (cz * count[1] + cy) * count[0] + cx; }
};

/// Cells at least as wide as the largest possible interaction range 2 r_max + skin.
CellGrid make_grid(const EngineState& s) {
  const Particles& p = s.particles;
  const Box& box = s.config.box;
  CellGrid grid;
  grid.periodic = {box.periodic_x, box.periodic_y, false};
  const double r_max = *std::max_element(p.radius_m.begin(), p.radius_m.end());
  const double range = 2.0 * r_max + s.config.skin_m;
  Vec3 lo = p.position_m[0], hi = p.position_m[0];
  for (const Vec3& x : p.position_m) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  std::array<double, 3> extent{};
  for (int a = 0; a < 3; ++a) {
    if (grid.periodic[static_cast<std::size_t>(a)]) {
      lo[a] = box.lo_m[a];
      extent[static_cast<std::size_t>(a)] = box.hi_m[a] - box.lo_m[a];
      const int n = static_cast<int>(std::floor(extent[static_cast<std::size_t>(a)] / range));
      if (n < 3) {
        throw InputError(InputProblem{"", "box",
                                      "periodic length " + std::to_string(extent[static_cast<std::size_t>(a)]) + " m",
                                      "at least 3 × (2 r_max + skin) = " + std::to_string(3 * range) + " m"});
      }
      grid.count[static_cast<std::size_t>(a)] = n;
    } else {
      extent[static_cast<std::size_t>(a)] = std::max(hi[a] - lo[a], range);
      grid.count[static_cast<std::size_t>(a)] =
          std::max(1, static_cast<int>(std::floor(extent[static_cast<std::size_t>(a)] / range)));
    }
  }
  // O(N) memory: coarsen the open axes while there are far more cells than particles.
  const double cell_limit = 4.0 * static_cast<double>(p.size()) + 64.0;
  const auto cells = [&] { return static_cast<double>(grid.count[0]) * grid.count[1] * grid.count[2]; };
  const auto coarsen_open_axes = [&] {
    bool changed = false;
    for (std::size_t a = 0; a < 3; ++a) {
      if (!grid.periodic[a] && grid.count[a] > 1) {
        grid.count[a] = (grid.count[a] + 1) / 2;
        changed = true;
      }
    }
    return changed;
  };
  while (cells() > cell_limit && coarsen_open_axes()) {
  }
  grid.lo = lo;
  for (int a = 0; a < 3; ++a)
    grid.inv_width[a] = grid.count[static_cast<std::size_t>(a)] / extent[static_cast<std::size_t>(a)];
  return grid;
}

void fill_cells(const EngineState& s, CellGrid& grid) {
  const auto& x = s.particles.position_m;
  const std::size_t n_cells = static_cast<std::size_t>(grid.count[0]) * grid.count[1] * grid.count[2];
  std::vector<int> cell_of(x.size());
  grid.cell_start.assign(n_cells + 1, 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    cell_of[i] = grid.index(grid.axis_cell(x[i], 0), grid.axis_cell(x[i], 1), grid.axis_cell(x[i], 2));
    ++grid.cell_start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) grid.cell_start[c + 1] += grid.cell_start[c];
  grid.cell_particles.resize(x.size());
  std::vector<int> fill(grid.cell_start.begin(), grid.cell_start.end() - 1);
  for (std::size_t i = 0; i < x.size(); ++i)
    grid.cell_particles[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] = static_cast<int>(i);
}

/// Neighbouring cell coordinate along an axis, or −1 when it falls off an open axis.
int neighbour_cell(int c, int offset, int count, bool periodic) {
  int n = c + offset;
  if (periodic) return (n + count) % count;
  return (n < 0 || n >= count) ? -1 : n;
}

/// Partners j > i within r_i + r_j + skin, ascending; fixed–fixed pairs never interact.
void collect_partners(const EngineState& s, const CellGrid& grid, std::size_t i, std::vector<int>& out) {
  const Particles& p = s.particles;
  out.clear();
  const Vec3& xi = p.position_m[i];
  const std::array<int, 3> c{grid.axis_cell(xi, 0), grid.axis_cell(xi, 1), grid.axis_cell(xi, 2)};
  for (int dz = -1; dz <= 1; ++dz) {
    const int cz = neighbour_cell(c[2], dz, grid.count[2], false);
    if (cz < 0) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      const int cy = neighbour_cell(c[1], dy, grid.count[1], grid.periodic[1]);
      if (cy < 0) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int cx = neighbour_cell(c[0], dx, grid.count[0], grid.periodic[0]);
        if (cx < 0) continue;
        const auto cell = static_cast<std::size_t>(grid.index(cx, cy, cz));
        for (int k = grid.cell_start[cell]; k < grid.cell_start[cell + 1]; ++k) {
          const auto j = static_cast<std::size_t>(grid.cell_particles[static_cast<std::size_t>(k)]);
          if (j <= i || (p.fixed[i] && p.fixed[j])) continue;
          const double reach = p.radius_m[i] + p.radius_m[j] + s.config.skin_m;
          if (s.separation(i, j).squaredNorm() < reach * reach) out.push_back(static_cast<int>(j));
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
}

double reduced_mass(double inv_mass_p, double inv_mass_q) { return 1.0 / (inv_mass_p + inv_mass_q); }

/// Block b starts at the moving particle of rank b·m/blocks (m moving): each block holds an equal
/// share of the moving particles, which carry nearly all pairs (fixed–fixed pairs are not listed),
/// wherever the scene puts its fixed ones (a floor listed last would otherwise fill empty blocks).
/// Depends on the fixed flags only, so it is the same at every rebuild and for every thread count.
void set_block_starts(PairList& list, const std::vector<int>& moving, std::size_t n) {
  const std::size_t m = std::max<std::size_t>(moving.size(), 1);
  const std::size_t blocks = std::min(pair_block_count(m), m);
  list.block_start.assign(blocks + 1, static_cast<int>(n));
  list.block_moving_start.assign(blocks + 1, moving.size());
  list.block_start[0] = 0;
  list.block_moving_start[0] = 0;
  for (std::size_t b = 1; b < blocks && b * m / blocks < moving.size(); ++b) {
    list.block_start[b] = moving[b * m / blocks];
    list.block_moving_start[b] = b * m / blocks;
  }
}

/// Work of each block, for ThreadShare: its listed pairs plus its moving particles (their kicks).
void set_block_work(PairList& list) {
  const std::size_t blocks = list.block_start.size() - 1;
  list.block_work_prefix.assign(blocks + 1, 0);
  for (std::size_t b = 0; b < blocks; ++b) {
    const auto pairs = static_cast<std::size_t>(list.row_start[static_cast<std::size_t>(list.block_start[b + 1])] -
                                                list.row_start[static_cast<std::size_t>(list.block_start[b])]);
    const std::size_t moving = list.block_moving_start[b + 1] - list.block_moving_start[b];
    list.block_work_prefix[b + 1] = list.block_work_prefix[b] + pairs + moving;
  }
}

/// Blocks of consecutive indices, and a slot for every pair whose members fall in different
/// blocks; a particle's slots are contiguous and ordered by ascending row (from the column view).
void assign_cross_slots(PairList& list, const std::vector<std::uint8_t>& fixed, const std::vector<int>& moving,
                        std::size_t n) {
  set_block_starts(list, moving, n);
  const std::size_t blocks = list.block_start.size() - 1;
  std::vector<int> block_of(n);
  for (std::size_t b = 0; b < blocks; ++b) {
    for (int i = list.block_start[b]; i < list.block_start[b + 1]; ++i)
      block_of[static_cast<std::size_t>(i)] = static_cast<int>(b);
  }
  std::vector<int> row_of(list.partner.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = list.row_start[i]; k < list.row_start[i + 1]; ++k)
      row_of[static_cast<std::size_t>(k)] = static_cast<int>(i);
  }
  list.cross_slot.assign(list.partner.size(), -1);
  list.cross_col_start.assign(n + 1, 0);
  int slot = 0;
  for (std::size_t q = 0; q < n; ++q) {
    for (int c = list.col_start[q]; c < list.col_start[q + 1]; ++c) {
      const auto k = static_cast<std::size_t>(list.col_pair[static_cast<std::size_t>(c)]);
      if (fixed[q]) {
        list.cross_slot[k] = no_reaction;
      } else if (block_of[static_cast<std::size_t>(row_of[k])] != block_of[q]) {
        list.cross_slot[k] = slot++;
      }
    }
    list.cross_col_start[q + 1] = slot;
  }
  list.cross_slot_count = static_cast<std::size_t>(slot);
  set_block_work(list);
}

void build_pairs(EngineState& s) {
  const Particles& p = s.particles;
  const std::size_t n = p.size();
  CellGrid grid = make_grid(s);
  fill_cells(s, grid);
  PairList old = std::move(s.pairs);
  PairList& list = s.pairs;
  list = PairList{};
  list.row_start.assign(n + 1, 0);
  std::vector<int> partners;
  for (std::size_t i = 0; i < n; ++i) {
    collect_partners(s, grid, i, partners);
    // carry history: both rows are sorted by partner
    int k_old = old.row_start.size() > i + 1 ? old.row_start[i] : 0;
    const int k_old_end = old.row_start.size() > i + 1 ? old.row_start[i + 1] : 0;
    for (int j : partners) {
      while (k_old < k_old_end && old.partner[static_cast<std::size_t>(k_old)] < j) ++k_old;
      const bool carried = k_old < k_old_end && old.partner[static_cast<std::size_t>(k_old)] == j;
      list.partner.push_back(j);
      list.spring_m.push_back(carried ? old.spring_m[static_cast<std::size_t>(k_old)] : Vec3::Zero());
      list.rolling_rad.push_back(carried ? old.rolling_rad[static_cast<std::size_t>(k_old)] : Vec3::Zero());
      const PairMaterial& m = s.material(p.material[i], p.material[static_cast<std::size_t>(j)]);
      const double mu = reduced_mass(p.inv_mass_1_kg[i], p.inv_mass_1_kg[static_cast<std::size_t>(j)]);
      list.damping_n_kg_s.push_back(m.damping_n_per_sqrt_kg * std::sqrt(mu));
      list.damping_t_kg_s.push_back(m.damping_t_per_sqrt_kg * std::sqrt(mu));
      const double r_q = p.radius_m[static_cast<std::size_t>(j)];
      list.reduced_radius_m.push_back(p.radius_m[i] * r_q / (p.radius_m[i] + r_q));
    }
    list.row_start[i + 1] = static_cast<int>(list.partner.size());
  }
  // transposed view, filled row by row so each column lists its pairs by ascending row
  list.col_start.assign(n + 1, 0);
  for (int j : list.partner) ++list.col_start[static_cast<std::size_t>(j) + 1];
  for (std::size_t k = 0; k < n; ++k) list.col_start[k + 1] += list.col_start[k];
  list.col_pair.resize(list.partner.size());
  std::vector<int> fill(list.col_start.begin(), list.col_start.end() - 1);
  for (std::size_t k = 0; k < list.partner.size(); ++k) {
    list.col_pair[static_cast<std::size_t>(fill[static_cast<std::size_t>(list.partner[k])]++)] = static_cast<int>(k);
  }
  assign_cross_slots(list, p.fixed, s.moving, n);
  list.fixed_with_rows.clear();
  for (const int i : s.fixed)
    if (list.row_start[static_cast<std::size_t>(i) + 1] > list.row_start[static_cast<std::size_t>(i)])
      list.fixed_with_rows.push_back(i);
}

template <class WallType>
void collect_wall(EngineState& s, const WallList& old, int& wall_index, const WallType& wall) {
  const Particles& p = s.particles;
  WallList& list = s.wall_list;
  const auto w = static_cast<std::size_t>(wall_index);
  int k_old = old.wall_start.size() > w + 1 ? old.wall_start[w] : 0;
  const int k_old_end = old.wall_start.size() > w + 1 ? old.wall_start[w + 1] : 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.fixed[i]) continue;
    const double reach = p.radius_m[i] + s.config.skin_m;
    if ((wall.closest_point(p.position_m[i]) - p.position_m[i]).squaredNorm() >= reach * reach) continue;
    while (k_old < k_old_end && old.particle[static_cast<std::size_t>(k_old)] < static_cast<int>(i)) ++k_old;
    const bool carried = k_old < k_old_end && old.particle[static_cast<std::size_t>(k_old)] == static_cast<int>(i);
    list.particle.push_back(static_cast<int>(i));
    list.spring_m.push_back(carried ? old.spring_m[static_cast<std::size_t>(k_old)] : Vec3::Zero());
    list.rolling_rad.push_back(carried ? old.rolling_rad[static_cast<std::size_t>(k_old)] : Vec3::Zero());
    const PairMaterial& m = s.material(p.material[i], wall.material);
    const double mu = p.mass_kg[i];
    list.damping_n_kg_s.push_back(m.damping_n_per_sqrt_kg * std::sqrt(mu));
    list.damping_t_kg_s.push_back(m.damping_t_per_sqrt_kg * std::sqrt(mu));
  }
  list.wall_start.push_back(static_cast<int>(list.particle.size()));
  ++wall_index;
}

void build_walls(EngineState& s) {
  WallList old = std::move(s.wall_list);
  s.wall_list = WallList{};
  int wall_index = 0;
  std::apply(
      [&](const auto&... per_type) {
        (..., [&] {
          for (const auto& wall : per_type) collect_wall(s, old, wall_index, wall);
        }());
      },
      s.walls.walls);
}

}  // namespace

std::size_t pair_block_count(std::size_t moving) {
  const double target = static_cast<double>(moving) / static_cast<double>(moving_particles_per_pair_block);
  std::size_t blocks = 2;
  while (blocks < max_pair_blocks && static_cast<double>(blocks) * std::sqrt(2.0) < target) blocks *= 2;
  return blocks;
}

ThreadShare thread_share(const PairList& list, int thread, int threads) {
  const std::vector<std::size_t>& prefix = list.block_work_prefix;
  const std::size_t total = prefix.back();
  // thread t starts at the block boundary nearest to t/T of the total work (thread T: the end)
  const auto first_block_of = [&](int t) {
    if (t >= threads) return prefix.size() - 1;
    const std::size_t target = total * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
    auto b = static_cast<std::size_t>(std::lower_bound(prefix.begin(), prefix.end() - 1, target) - prefix.begin());
    if (b > 0 && target - prefix[b - 1] < prefix[b] - target) --b;  // the nearer block boundary
    return b;
  };
  ThreadShare share;
  share.first_block = first_block_of(thread);
  share.end_block = first_block_of(thread + 1);
  share.first_moving = list.block_moving_start[share.first_block];
  share.end_moving = list.block_moving_start[share.end_block];
  return share;
}

std::pair<std::size_t, std::size_t> fixed_of_share(const PairList& list, const std::vector<int>& fixed,
                                                   const ThreadShare& share) {
  const auto rank_of_block = [&](std::size_t block) {
    const int first = list.block_start[block];
    return static_cast<std::size_t>(std::lower_bound(fixed.begin(), fixed.end(), first) - fixed.begin());
  };
  return {rank_of_block(share.first_block), rank_of_block(share.end_block)};
}

namespace {
/// Grains on each side of one whose Vec3 state may share its 64-byte cache line.
constexpr std::size_t line_neighbours = 2;

/// The thread of each moving grain among `threads` (−1 for the fixed particles).
std::vector<int> owners(const PairList& list, const std::vector<int>& moving, const std::vector<ThreadShare>& shares) {
  std::vector<int> owner(list.row_start.size() - 1, -1);
  for (std::size_t t = 0; t < shares.size(); ++t)
    for (std::size_t r = shares[t].first_moving; r < shares[t].end_moving; ++r)
      owner[static_cast<std::size_t>(moving[r])] = static_cast<int>(t);
  return owner;
}

/// The grains that wait for the lower threads' rows: those the rows read (their moving partners in
/// higher threads), and those whose state shares a cache line with one of them. Kicked while the
/// lower thread's rows read that line, a grain would take the line from them, and they it back.
std::vector<char> waiting_grains(const PairList& list, const std::vector<int>& owner,
                                 const std::vector<ThreadShare>& shares) {
  std::vector<char> read(owner.size(), 0);
  for (std::size_t t = 0; t < shares.size(); ++t) {
    for (auto p = static_cast<std::size_t>(list.block_start[shares[t].first_block]);
         p < static_cast<std::size_t>(list.block_start[shares[t].end_block]); ++p)
      for (auto k = static_cast<std::size_t>(list.row_start[p]); k < static_cast<std::size_t>(list.row_start[p + 1]);
           ++k) {
        const auto q = static_cast<std::size_t>(list.partner[k]);
        if (owner[q] > static_cast<int>(t)) read[q] = 1;
      }
  }
  std::vector<char> waits(read);
  for (std::size_t i = 0; i < read.size(); ++i) {
    if (!read[i]) continue;
    const std::size_t first = i >= line_neighbours ? i - line_neighbours : 0;
    for (std::size_t j = first; j <= std::min(i + line_neighbours, read.size() - 1); ++j)
      if (owner[j] == owner[i]) waits[j] = 1;
  }
  return waits;
}
}  // namespace

KickOrder make_kick_order(const PairList& list, const WallList& walls, const std::vector<int>& moving, int threads,
                          std::int64_t list_build) {
  KickOrder order;
  order.dependent_start.resize(static_cast<std::size_t>(threads));
  order.threads = threads;
  order.list_build = list_build;
  std::vector<ThreadShare> shares;
  for (int t = 0; t < threads; ++t) shares.push_back(thread_share(list, t, threads));
  const std::vector<int> owner = owners(list, moving, shares);
  const std::vector<char> dependent = waiting_grains(list, owner, shares);
  const auto waits = [&](int i) { return dependent[static_cast<std::size_t>(i)] != 0; };
  for (std::size_t t = 0; t < shares.size(); ++t) {
    const auto first = moving.begin() + static_cast<std::ptrdiff_t>(shares[t].first_moving);
    const auto end = moving.begin() + static_cast<std::ptrdiff_t>(shares[t].end_moving);
    std::copy_if(first, end, std::back_inserter(order.grains), [&](int i) { return !waits(i); });
    order.dependent_start[t] = order.grains.size();
    std::copy_if(first, end, std::back_inserter(order.grains), waits);
  }
  // per thread: the wall candidates of its independent grains, then of its dependent ones
  std::vector<std::vector<int>> parts(2 * shares.size());
  for (std::size_t k = 0; k < walls.particle.size(); ++k) {
    const int i = walls.particle[k];
    parts[2 * static_cast<std::size_t>(owner[static_cast<std::size_t>(i)]) + (waits(i) ? 1 : 0)].push_back(
        static_cast<int>(k));
  }
  for (const std::vector<int>& part : parts) {
    order.walls.insert(order.walls.end(), part.begin(), part.end());
    order.wall_start.push_back(order.walls.size());
  }
  return order;
}

void rebuild_lists(EngineState& s) {
  build_pairs(s);
  build_walls(s);
  for (Vec3& d : s.displacement_m) d.setZero();
  ++s.stats.rebuilds;
  s.stats.pairs_in_list = s.pairs.size();
}

}  // namespace tidepile::dem::detail
