// tidepile: the workflow runner. Reads a workflow YAML (or the embedded default), expands its
// matrix, and runs the stage executables that are not already in the content-addressed store.
// Unlike the stages it has subcommands, so it declares its own CLI11 options; parsing and exit
// codes go through libs/cli like every stage.
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include "live_progress.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/cli/command_line.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/log.hpp"
#include "tidepile/core/text_file.hpp"
#include "tidepile/core/version.hpp"
#include "tidepile/workflow/graph.hpp"
#include "tidepile/workflow/runner.hpp"
#include "tidepile/workflow/slurm_executor.hpp"

namespace tidepile {
std::string_view default_workflow_yaml();
}

using namespace tidepile;
using namespace tidepile::workflow;
namespace fs = std::filesystem;

namespace {

struct Options {
  std::string workflow;
  std::string store;
  std::size_t jobs = 1;
  int threads = 0;
  bool dry_run = false;
  std::vector<std::string> force;
  std::vector<std::string> only;
  std::vector<std::string> stage_path;
  std::string format = "text";
  std::string stage;
  std::string log_level = "info";
  std::string executor = "local";
  std::vector<std::string> sbatch_args;
  double poll_s = 10;
  double array_window_s = 30;
  double progress_log_s = 30;
};

Workflow load(const Options& o) {
  Workflow wf = o.workflow.empty()
                    ? parse_workflow(std::string(default_workflow_yaml()), "<embedded apophis-2029-quick>",
                                     "apophis-2029-quick", fs::current_path())
                    : load_workflow(o.workflow);
  if (!o.store.empty()) wf.store = fs::absolute(o.store);
  for (const auto& restriction : o.only) restrict_matrix(wf, restriction);
  for (const auto& stage : o.force)
    if (wf.find(stage) == nullptr)
      throw InputError(InputProblem{"command line", "--force", "'" + stage + "'", "a stage of " + wf.source});
  return wf;
}

RunOptions run_options(const Options& o) {
  RunOptions r;
  r.jobs = std::max<std::size_t>(1, o.jobs);
  r.threads = o.threads;
  r.force = {o.force.begin(), o.force.end()};
  r.stage_path = {o.stage_path.begin(), o.stage_path.end()};
  return r;
}

void print_plan(const Graph& g, const std::vector<Outcome>& outcomes) {
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    std::cout << fmt::format("{:<9} {:<44} {}\n", to_string(outcomes[i].status), g.instances[i].label(),
                             outcomes[i].status == Status::cached ? "" : outcomes[i].reason);
}

/// The dry run's last line: how many instances would run and, from the recorded run times, what
/// they would cost (stage time, and wall time at -j, an optimistic bound: it assumes full slots).
void print_estimate(const Runner::CostEstimate& e, std::size_t jobs) {
  if (e.to_run == 0) return void(std::cout << "nothing to run: every instance is cached\n");
  const std::size_t known = e.to_run - e.unknown;
  std::cout << fmt::format("{} instances to run", e.to_run);
  if (known > 0)
    std::cout << fmt::format(
        "; {} of them from recorded run times: {:.1f} s of stage time, about {:.1f} s of wall "
        "time at -j {}",
        known, e.stage_s, e.stage_s / static_cast<double>(jobs), jobs);
  if (e.unknown > 0) std::cout << fmt::format("; {} of stages never run in this store (no estimate)", e.unknown);
  std::cout << "\n";
}

int summarise(const Graph& g, const std::vector<Outcome>& outcomes, const Runner& runner) {
  std::map<Status, int> count;
  for (const auto& o : outcomes) ++count[o.status];
  for (std::size_t i = 0; i < outcomes.size(); ++i)
    if (outcomes[i].status == Status::failed || outcomes[i].status == Status::skipped)
      std::cerr << fmt::format("{:<8} {}: {}\n", to_string(outcomes[i].status), g.instances[i].label(),
                               outcomes[i].status == Status::failed ? outcomes[i].message : outcomes[i].reason);
  std::cout << fmt::format("{} instances: {} ran, {} cached, {} failed, {} skipped. Outputs: {}\nOpen {}\n",
                           outcomes.size(), count[Status::ran], count[Status::cached], count[Status::failed],
                           count[Status::skipped], (runner.run_dir() / "outputs").string(),
                           runner.run_index().string());
  return count[Status::failed] + count[Status::skipped] > 0 ? 1 : 0;
}

int cmd_run(const Options& o) {
  const Workflow wf = load(o);
  const Graph g = build_graph(wf);
  RunOptions options = run_options(o);
  if (!o.dry_run) options.on_progress = live_progress(o.progress_log_s);
  Runner runner(wf, g, options);
  if (o.dry_run) {
    const auto plan = runner.plan();
    print_plan(g, plan);
    print_estimate(runner.estimate(plan), options.jobs);
    return 0;
  }
  std::unique_ptr<Executor> executor;
  if (o.executor == "slurm") {
    SlurmOptions slurm;
    slurm.max_jobs = std::max<std::size_t>(1, o.jobs);
    slurm.sbatch_args = o.sbatch_args;
    slurm.poll_interval_s = o.poll_s;
    slurm.array_window_s = o.array_window_s;
    slurm.ledger_dir = runner.store().root() / "slurm";
    executor = std::make_unique<SlurmExecutor>(slurm);
  } else {
    executor = std::make_unique<LocalExecutor>(std::max<std::size_t>(1, o.jobs));
  }
  std::vector<Outcome> outcomes;
  try {
    outcomes = runner.run(*executor);
  } catch (...) {
    end_live_progress();  // the error's message on a line of its own
    throw;
  }
  end_live_progress();
  return summarise(g, outcomes, runner);
}

int cmd_status(const Options& o) {
  const Workflow wf = load(o);
  const Graph g = build_graph(wf);
  Runner runner(wf, g, run_options(o));
  const auto outcomes = runner.plan();
  std::cout << fmt::format("{} ({}): store {}\n", wf.name, wf.source, wf.store.string());
  for (const auto& stage : g.stage_order) {
    int cached = 0, todo = 0;
    for (const auto i : g.instances_of(stage)) (outcomes[i].status == Status::cached ? cached : todo)++;
    std::cout << fmt::format("  {:<16} {:>4} cached {:>4} to run\n", stage, cached, todo);
  }
  return 0;
}

int cmd_dag(const Options& o) {
  const Graph g = build_graph(load(o));
  std::cout << (o.format == "dot" ? graph_dot(g) : graph_text(g));
  return 0;
}

int cmd_gc(const Options& o) {
  const Workflow wf = load(o);
  const Store store(wf.store);
  std::set<std::string> referenced;
  for (const auto& run : fs::directory_iterator(store.root() / "runs")) {
    const fs::path manifest = run.path() / "manifest.yaml";
    if (!fs::exists(manifest)) continue;
    for (const auto& entry : YAML::LoadFile(manifest.string())["instances"])
      referenced.insert(entry["key"].as<std::string>(""));
  }
  // A live run has written no manifest yet: keep whatever was published or used since the oldest
  // live run began, and whatever a runner is building (its key's lock is held).
  const auto starts = store.live_run_starts();
  const double oldest_live = starts.empty() ? 1e300 : *std::min_element(starts.begin(), starts.end());
  int removed = 0, kept_for_runs = 0;
  for (const auto& key : store.keys()) {
    if (referenced.count(key)) continue;
    if (store.last_used(key) >= oldest_live - 1.0) {
      ++kept_for_runs;
      continue;
    }
    if (const Store::Lock lock = store.try_lock(key); !lock.held()) continue;
    if (!o.dry_run) store.remove(key);
    ++removed;
  }
  int checkpoints = 0;  // of interrupted stages no recorded run will continue, nor a runner now
  for (const auto& key : store.resume_keys())
    if (const Store::Lock lock = store.try_lock(key); !referenced.count(key) && lock.held()) {
      if (!o.dry_run) fs::remove_all(store.resume_dir(key));
      ++checkpoints;
    }
  std::cout << fmt::format(
      "{} {} unreferenced entries and {} interrupted stages' work directories of {}{}\n",
      o.dry_run ? "would remove" : "removed", removed, checkpoints, store.root().string(),
      starts.empty() ? "" : fmt::format("; kept {} entries of the {} runs in progress", kept_for_runs, starts.size()));
  return 0;
}

int cmd_show(const Options& o) {
  const Workflow wf = load(o);
  if (wf.find(o.stage) == nullptr)
    throw InputError(InputProblem{"command line", "STAGE", "'" + o.stage + "'", "a stage of " + wf.source});
  const Graph g = build_graph(wf);
  Runner runner(wf, g, run_options(o));
  const auto outcomes = runner.plan();
  for (const auto i : g.instances_of(o.stage)) {
    std::cout << fmt::format("{}: {}\n", g.instances[i].label(), to_string(outcomes[i].status));
    if (outcomes[i].status != Status::cached) continue;
    std::cout << fmt::format("  artifact: {}\n  key: {}\n", outcomes[i].output.string(), outcomes[i].key);
    if (outcomes[i].output.extension() != ".h5") {  // a stage without an artifact: what it printed
      const std::string text = read_text_file(outcomes[i].output).value_or("");
      std::istringstream lines(text);
      for (std::string line; std::getline(lines, line);) std::cout << "    " << line << "\n";
      continue;
    }
    const auto p = artifact::Reader(outcomes[i].output).provenance();
    std::cout << fmt::format("  producer: {} {}\n  wall time: {:.3f} s, threads {}\n", p.producer, p.producer_version,
                             p.wall_time_s, p.threads);
    for (const auto& [name, hash] : p.input_hashes) std::cout << fmt::format("  input {}: {}\n", name, hash);
    for (const auto& e : p.error_estimates)
      std::cout << fmt::format("  error {}: {} [{}] ({})\n", e.name, e.value, e.unit, e.description);
    std::cout << "  parameters:\n";
    std::istringstream lines(p.parameters_yaml);
    for (std::string line; std::getline(lines, line);) std::cout << "    " << line << "\n";
  }
  return 0;
}

void add_workflow_options(CLI::App* cmd, Options& o) {
  cmd->add_option("workflow", o.workflow, "Workflow YAML file (default: the embedded apophis-2029-quick)");
  cmd->add_option(
      "--store", o.store,
      "Content-addressed store (default: the workflow's `store:`, else ./.tidepile of the current directory, "
      "for a workflow file as for the embedded default)");
  cmd->add_option("--stage-path", o.stage_path, "Directory searched first for tidepile-<stage> executables");
  cmd->add_option("--only", o.only,
                  "Keep only these values of a matrix axis, AXIS=VALUE[,VALUE...] (repeatable; a campaign's shard: "
                  "its run is named WORKFLOW.AXIS-VALUE..., its instances keep their cache keys)")
      ->allow_extra_args(false);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "tidepile: runs workflows of tidepile stages with a content-addressed cache.\n"
      "`tidepile` alone is `tidepile run`: it runs the embedded default workflow (apophis-2029-quick) "
      "with its store in ./.tidepile of the current directory. `tidepile run -n` shows what would run.",
      "tidepile"};
  app.require_subcommand(0, 1);
  Options o;
  bool show_version = false;
  app.add_flag("--version", show_version, "Print the version and exit");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error or off")->default_str("info");
  auto* run = app.add_subcommand("run", "Run what is not cached (in parallel with -j)");
  add_workflow_options(run, o);
  run->add_option("-j,--jobs", o.jobs, "Stages run at once")->default_str("1")->check(CLI::PositiveNumber);
  run->add_option("--threads", o.threads, "Threads shared by running stages (0: all cores)")->default_str("0");
  run->add_flag("-n,--dry-run", o.dry_run, "Show what would run and why; run nothing");
  // one stage per --force, so that `--force STAGE WORKFLOW` leaves the workflow its own argument
  run->add_option("--force", o.force, "Rerun this stage even if cached (repeatable: --force a --force b)")
      ->allow_extra_args(false);
  run->add_option("--executor", o.executor,
                  "local (child processes) or slurm (batch jobs: a stage's ready runs as one job array)")
      ->default_str("local")
      ->check(CLI::IsMember({"local", "slurm"}));
  run->add_option("--sbatch-arg", o.sbatch_args,
                  "Extra sbatch argument for --executor slurm, e.g. --sbatch-arg=--partition=long (repeatable)")
      ->allow_extra_args(false);
  run->add_option("--poll", o.poll_s, "Seconds between looks for finished Slurm jobs")->default_str("10");
  run->add_option("--array-window", o.array_window_s,
                  "Seconds a ready stage run waits for others of its stage, to go to Slurm with them as one job "
                  "array (none waits while no other job runs)")
      ->default_str("30")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--progress-every", o.progress_log_s,
                  "Seconds between 'progress:' lines when stderr is not a terminal (on a terminal the running "
                  "stages' progress and the run's ETA are shown in place)")
      ->default_str("30")
      ->check(CLI::PositiveNumber);
  auto* status = app.add_subcommand("status", "Per stage: how many instances are cached or to run");
  add_workflow_options(status, o);
  auto* dag = app.add_subcommand("dag", "Print the expanded graph of stage instances");
  add_workflow_options(dag, o);
  dag->add_option("--format", o.format, "text or dot (Graphviz)")->check(CLI::IsMember({"text", "dot"}));
  auto* gc = app.add_subcommand("gc",
                                "Remove store entries that no recorded run references, and the work directories "
                                "(checkpoints) of interrupted stages");
  add_workflow_options(gc, o);
  gc->add_flag("-n,--dry-run", o.dry_run, "Only count them");
  auto* show =
      app.add_subcommand("show", "Parameters, provenance, error estimates and run time of a stage's artifacts");
  show->add_option("stage", o.stage, "Stage name")->required();
  add_workflow_options(show, o);
  if (const auto code = cli::parse_or_exit(app, argc, argv, "tidepile")) return *code;
  if (show_version) return std::cout << "tidepile " << version() << "\n", 0;
  return cli::run_guarded([&] {
    init_logging(o.log_level);
    if (*status) return cmd_status(o);
    if (*dag) return cmd_dag(o);
    if (*gc) return cmd_gc(o);
    if (*show) return cmd_show(o);
    return cmd_run(o);  // `tidepile` alone runs the embedded default workflow
  });
}
