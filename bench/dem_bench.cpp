// DEM throughput benchmark (docs/BENCHMARKS.md): particle-steps per second on the shared
// pile-2000 bed and on a 20000-grain bed tiled from it, for chosen threads, materials and walls.
//
//   tidepile-bench-dem [--scene pile2000|bed20000] [--threads 1,2] [--material glass_beads]
//                      [--walls on|off] [--order file|morton|engine|shuffled] [--dt 1.5e-3] [--gravity 1e-4]
//                      [--seconds 20 | --steps N] [--warmup 1000] [--csv PATH]
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/rng.hpp"
#include "tidepile/dem/simulation.hpp"

using namespace tidepile;
using namespace tidepile::dem;

namespace {

struct Grain {
  bool fixed;
  Vec3 position_m;
  double radius_m, mass_kg;
};

constexpr double box_length_m = 0.36;  // bench/README: periodic x, y over [0, 0.36] m

std::vector<Grain> read_pile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(InputProblem{path, "", "unreadable", "the pile-2000.csv of shared/bench"});
  std::vector<Grain> grains;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("id", 0) == 0) continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream row(line);
    long id = 0;
    int frozen = 0;
    Grain g{};
    row >> id >> frozen >> g.position_m.x() >> g.position_m.y() >> g.position_m.z() >> g.radius_m >> g.mass_kg;
    g.fixed = frozen == 1;
    grains.push_back(g);
  }
  return grains;
}

/// The 20000-grain dense bed: the settled 2000-grain bed tiled 5 × 2 in x, y (still periodic).
std::vector<Grain> tile(const std::vector<Grain>& cell, int nx, int ny) {
  std::vector<Grain> out;
  for (int ix = 0; ix < nx; ++ix) {
    for (int iy = 0; iy < ny; ++iy) {
      for (Grain g : cell) {
        g.position_m += Vec3(ix * box_length_m, iy * box_length_m, 0);
        out.push_back(g);
      }
    }
  }
  return out;
}

struct Options {
  std::string scene = "pile2000", material = "glass_beads", order = "file", isa = "best", csv;
  std::vector<int> threads{1, 2};
  bool walls = true;
  bool governor = false;       // off: the thread counts asked for are what is timed
  double dt_s = 1.5e-3;        // bench/README; a tiny dt freezes the bed to compare variants on one configuration
  double gravity_m_s2 = 1e-4;  // along −z; 0 leaves the force-term pass out
  double seconds = 20;
  long long steps = 0;  // > 0: time exactly this many steps instead of `seconds`
  int warmup = 1000;
};

/// --help, with the defaults read from Options so that they are stated in one place.
std::string usage() {
  const Options d;
  std::ostringstream u;
  u << "tidepile-bench-dem: DEM particle-steps per second (docs/BENCHMARKS.md)\n"
    << "  --scene pile2000|bed20000|open  shared/bench/pile-2000.csv, or it tiled 5 x 2 (20000 grains), or the\n"
    << "                                --csv bed as it stands in an open (not periodic) box, e.g. a sandpile\n"
    << "                                exported by scripts/sandpile_bench_csv.py [" << d.scene << "]\n"
    << "  --threads LIST                comma-separated thread counts, one run each [";
  for (std::size_t k = 0; k < d.threads.size(); ++k) u << (k ? "," : "") << d.threads[k];
  u << "]\n"
    << "  --material NAME               gravel, glass_beads or smooth (SPEC §3) [" << d.material << "]\n"
    << "  --walls on|off                the floor plane under the frozen layer [" << (d.walls ? "on" : "off") << "]\n"
    << "  --governor on|off             the stages' choice of team per chunk of steps (dem::ThreadGovernor):\n"
    << "                                each thread count is then the largest team [" << (d.governor ? "on" : "off")
    << "]\n"
    << "  --order file|morton|engine|shuffled  grain order before the scene is built (engine: dem::engine_order,\n"
    << "                                moving grains by bisection into the pair blocks) [" << d.order << "]\n"
    << "  --dt S                        time step in s; a tiny one (1e-12) freezes the bed [" << d.dt_s << "]\n"
    << "  --gravity M/S2                along -z in m/s^2; 0 leaves the force-term pass out [" << d.gravity_m_s2
    << "]\n"
    << "  --seconds S | --steps N       time at least S s of wall time, or exactly N steps [" << d.seconds << " s]\n"
    << "  --warmup N                    steps before the timed window [" << d.warmup << "]\n"
    << "  --isa best|avx512|avx2|baseline  the pair kernel's copy: the widest the CPU has, 8 or 4 contacts\n"
    << "                                per SIMD lane set, or the build's own target (SSE2), one at a time;\n"
    << "                                bit-identical results either way [" << d.isa << "]\n"
    << "  --csv PATH                    the bed (id, frozen, x, y, z, radius, mass; SI) [shared/bench/pile-2000.csv]\n"
    << "Prints one line per thread count: wall and per-CPU-second M particle-steps/s, contacts/grain, and\n"
    << "state=, a digest of the final state: with --steps, equal for every thread count (bit-identical).\n";
  return u.str();
}

Options parse(int argc, char** argv) {
  Options o;
  o.csv = std::string(TIDEPILE_SOURCE_DIR) + "/../shared/bench/pile-2000.csv";
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--help" || arg == "-h") {
      std::cout << usage();
      std::exit(0);
    }
  }
  if (argc % 2 == 0)
    throw InputError(InputProblem{"command line", argv[argc - 1], "(no value)", "--KEY VALUE pairs (see --help)"});
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string key = argv[a], value = argv[a + 1];
    if (key == "--scene") {
      if (value != "pile2000" && value != "bed20000" && value != "open")
        throw InputError(InputProblem{"command line", key, value, "pile2000, bed20000 or open"});
      o.scene = value;
    } else if (key == "--material") {
      o.material = value;
    } else if (key == "--walls") {
      o.walls = value == "on";
    } else if (key == "--governor") {
      o.governor = value == "on";
    } else if (key == "--order") {
      if (value != "file" && value != "morton" && value != "engine" && value != "shuffled")
        throw InputError(InputProblem{"command line", key, value, "file, morton, engine or shuffled"});
      o.order = value;
    } else if (key == "--dt") {
      o.dt_s = std::stod(value);
    } else if (key == "--gravity") {
      o.gravity_m_s2 = std::stod(value);
    } else if (key == "--seconds") {
      o.seconds = std::stod(value);
    } else if (key == "--steps") {
      o.steps = std::stoll(value);
    } else if (key == "--warmup") {
      o.warmup = std::stoi(value);
    } else if (key == "--csv") {
      o.csv = value;
    } else if (key == "--isa") {
      if (value != "best" && value != "avx512" && value != "avx2" && value != "baseline")
        throw InputError(InputProblem{"command line", key, value, "best, avx512, avx2 or baseline"});
      o.isa = value;
    } else if (key == "--threads") {
      o.threads.clear();
      std::istringstream list(value);
      for (std::string t; std::getline(list, t, ',');) o.threads.push_back(std::stoi(t));
    } else {
      throw InputError(InputProblem{
          "command line", key, value,
          "--scene --threads --material --walls --order --dt --gravity --seconds --steps --warmup --isa --csv"});
    }
  }
  return o;
}

void reorder(std::vector<Grain>& grains, const std::string& order) {
  std::vector<std::size_t> perm(grains.size());
  std::iota(perm.begin(), perm.end(), std::size_t{0});
  if (order == "morton") {
    std::vector<Vec3> x;
    for (const Grain& g : grains) x.push_back(g.position_m);
    perm = morton_order(x);
  } else if (order == "engine") {
    Particles p;
    for (const Grain& g : grains) p.add(0, g.position_m, g.radius_m, g.mass_kg, 0, g.fixed);
    perm = engine_order(p);
  } else if (order == "shuffled") {
    Rng rng(12345);
    for (std::size_t i = perm.size() - 1; i > 0; --i) std::swap(perm[i], perm[rng.next() % (i + 1)]);
  }
  std::vector<Grain> out;
  for (std::size_t i : perm) out.push_back(grains[i]);
  grains = out;
}

std::unique_ptr<Simulation> make_scene(const std::vector<Grain>& grains, const Options& o, double length_x,
                                       double length_y) {
  Particles p;
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const Grain& g = grains[i];
    p.add(static_cast<std::int64_t>(i), g.position_m, g.radius_m, g.mass_kg, 0, g.fixed);
  }
  SimulationConfig config;
  config.dt_s = o.dt_s;
  config.skin_m = 3e-3;
  config.adaptive_threads = o.governor;
  config.kernel_isa = o.isa == "baseline" ? KernelIsa::baseline
                      : o.isa == "avx2"   ? KernelIsa::avx2
                      : o.isa == "avx512" ? KernelIsa::avx512
                                          : KernelIsa::best_available;
  // an open scene (length 0) has no box: its grains lie where the bed put them
  if (length_x > 0) config.box = Box{true, true, Vec3::Zero(), Vec3(length_x, length_y, 0)};
  auto sim = std::make_unique<Simulation>(std::move(p), std::vector<Material>{material_by_name(o.material)}, config);
  if (o.walls) sim->add_wall(PlaneWall{Vec3::Zero(), Vec3::UnitZ(), 0});
  if (o.gravity_m_s2 != 0) sim->add_force_term(std::make_unique<UniformGravity>(Vec3(0, 0, -o.gravity_m_s2)));
  return sim;
}

/// First 16 hex digits of the SHA-256 of the positions, velocities and spins: equal digests for
/// different thread counts (with --steps) show the runs bit-identical.
std::string state_digest(const Particles& p) {
  Sha256 hash;
  for (const auto* field : {&p.position_m, &p.velocity_m_s, &p.spin_rad_s})
    hash.update(field->data(), field->size() * sizeof(Vec3));
  return hash.hex().substr(0, 16);
}

/// Round trip of one cache line between two OpenMP threads, in ns: the least disturbed of 20 batches
/// of 2000 hand-overs. The DEM's 2-thread scaling depends on it (docs/BENCHMARKS.md): a virtual
/// machine's two cores may share an L3 (here ~95 ns) or not, and which it gets can change by the hour.
double cache_line_round_trip_ns() {
  constexpr int batches = 20, hand_overs = 2000;
  alignas(64) std::atomic<int> turn{0};
  double best_ns = 0;
#pragma omp parallel num_threads(2)
  {
    const int me = omp_get_thread_num();
    if (omp_get_num_threads() == 2) {
      for (int b = 0; b < batches; ++b) {
        const auto start = std::chrono::steady_clock::now();
        for (int k = 0; k < hand_overs; ++k) {
          while (turn.load(std::memory_order_acquire) != me) {
          }
          turn.store(1 - me, std::memory_order_release);
        }
        const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
        if (me == 0 && (b == 0 || ns / hand_overs < best_ns)) best_ns = ns / hand_overs;
      }
    }
  }
  return best_ns;
}

void run(const std::vector<Grain>& grains, const Options& o, double lx, double ly, int threads) {
  omp_set_num_threads(threads);
  auto sim = make_scene(grains, o, lx, ly);
  sim->step(o.warmup);
  const auto rebuilds_before = sim->neighbour_stats().rebuilds;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  std::int64_t steps = 0;
  double elapsed = 0;
  double contacts = 0;
  int samples = 0;
  while (o.steps > 0 ? steps < o.steps : elapsed < o.seconds) {
    sim->step(200);
    steps += 200;
    const NeighbourStats s = sim->neighbour_stats();
    contacts += (2.0 * static_cast<double>(s.pair_contacts) + static_cast<double>(s.wall_contacts)) /
                static_cast<double>(grains.size());
    ++samples;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const NeighbourStats s = sim->neighbour_stats();
  std::printf(
      "scene=%s N=%zu material=%s walls=%s order=%s dt=%g g=%g threads=%d steps=%lld seconds=%.2f "
      "Mparticle-steps/s=%.3f per-cpu-second=%.3f contacts/grain=%.2f list_pairs/grain=%.2f rebuilds=%lld "
      "variant=[%s] isa=%s state=%s\n",
      o.scene.c_str(), grains.size(), o.material.c_str(), o.walls ? "on" : "off", o.order.c_str(), o.dt_s,
      o.gravity_m_s2, threads, static_cast<long long>(steps), elapsed,
      static_cast<double>(grains.size()) * steps / elapsed / 1e6,
      static_cast<double>(grains.size()) * steps / cpu_seconds / 1e6, contacts / samples,
      static_cast<double>(s.pairs_in_list) / static_cast<double>(grains.size()),
      static_cast<long long>(s.rebuilds - rebuilds_before), sim->variant().c_str(), sim->kernel_isa().c_str(),
      state_digest(sim->particles()).c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o = parse(argc, argv);
    std::vector<Grain> grains = read_pile(o.csv);
    double lx = box_length_m, ly = box_length_m;
    if (o.scene == "open") lx = ly = 0;
    if (o.scene == "bed20000") {
      grains = tile(grains, 5, 2);
      lx = 5 * box_length_m;
      ly = 2 * box_length_m;
    }
    reorder(grains, o.order);
    if (std::any_of(o.threads.begin(), o.threads.end(), [](int t) { return t > 1; })) {
      const double round_trip_ns = cache_line_round_trip_ns();  // 0: OpenMP gave one thread
      if (round_trip_ns > 0) std::printf("core-to-core cache-line round trip: %.0f ns\n", round_trip_ns);
    }
    for (int t : o.threads) run(grains, o, lx, ly, t);
  } catch (const Error& e) {
    std::cerr << e.what() << "\n";
    return static_cast<int>(e.code());
  }
  return 0;
}
