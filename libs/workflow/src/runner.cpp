#include "tidepile/workflow/runner.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <csignal>
#include <fstream>
#include <numeric>
#include <sstream>
#include <thread>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/core/closest.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/process.hpp"
#include "tidepile/core/progress.hpp"
#include "tidepile/core/text_file.hpp"

namespace tidepile::workflow {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }

std::string last_lines(const std::string& text, std::size_t count) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  std::string out;
  for (std::size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i)
    out += (out.empty() ? "" : "\n") + lines[i];
  return out;
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

/// A stage's code identity from its `--version` ("code <identity>" on its own line); a stage
/// without that line (an older build) is known by its label alone.
std::string code_line(const std::string& version_output) {
  std::istringstream in(version_output);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("code ", 0) == 0) return line.substr(5);
  return "label " + first_line(version_output);
}

/// Content hash of an input file: the artifact content hash for HDF5, the byte hash otherwise.
std::string file_hash(const fs::path& file) {
  try {
    return artifact::content_hash(file);
  } catch (const InputError&) {
    return sha256_file(file);  // not an HDF5 artifact; throws naming the file if unreadable
  }
}

/// The stage's parameter block: each value is already one YAML flow node written by the emitter
/// (workflow_file.cpp's value_text, ${axis} filled with safe matrix values), the key emitted here.
std::string block_yaml(const std::vector<std::pair<std::string, std::string>>& params) {
  std::string out;
  for (const auto& [key, text] : params) {
    YAML::Emitter k;
    k << key;
    out += std::string(k.c_str()) + ": " + text + "\n";
  }
  return out;
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

std::vector<fs::path> search_path(const std::vector<fs::path>& configured) {
  std::vector<fs::path> dirs = configured;
  if (const char* env = std::getenv("TIDEPILE_STAGE_PATH")) {
    std::stringstream in(env);
    for (std::string d; std::getline(in, d, ':');)
      if (!d.empty()) dirs.emplace_back(d);
  }
  if (!self_dir().empty()) dirs.push_back(self_dir());
  if (const char* env = std::getenv("PATH")) {
    std::stringstream in(env);
    for (std::string d; std::getline(in, d, ':');)
      if (!d.empty()) dirs.emplace_back(d);
  }
  return dirs;
}

}  // namespace

bool interrupted() { return g_interrupted != 0; }

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: waitpid returns so the loop can stop its jobs
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

std::string to_string(Status status) {
  switch (status) {
    case Status::cached:
      return "cached";
    case Status::will_run:
      return "will run";
    case Status::ran:
      return "ran";
    case Status::failed:
      return "FAILED";
    case Status::skipped:
      return "skipped";
  }
  return "?";
}

Runner::Runner(const Workflow& workflow, const Graph& graph, RunOptions options)
    : workflow_(workflow),
      graph_(graph),
      options_(std::move(options)),
      store_(workflow.store),
      lease_(store_.take_run_lease()) {
  const fs::path manifest = run_dir() / "manifest.yaml";
  if (!fs::exists(manifest)) return;
  for (const auto& entry : YAML::LoadFile(manifest.string())["instances"]) {
    const std::string key = entry["key"].as<std::string>("");
    if (const auto meta = key.empty() ? std::nullopt : store_.meta(key))
      previous_[entry["label"].as<std::string>()] = *meta;
  }
  std::map<std::string, std::vector<double>> recorded;  // stage -> its instances' last run times
  for (const Instance& inst : graph_.instances)
    if (const auto it = previous_.find(inst.label()); it != previous_.end())
      recorded[inst.stage].push_back(it->second.wall_time_s);
  for (auto& [stage, times] : recorded) {
    std::nth_element(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(times.size() / 2), times.end());
    stage_median_s_[stage] = times[times.size() / 2];
  }
}

fs::path Runner::run_dir() const { return store_.root() / "runs" / workflow_.name; }

namespace {

/// What `exe --emit-schema inputs` declares; nullopt for a stage that cannot say.
std::optional<std::vector<StageTool::Input>> declared_inputs(const fs::path& exe) {
  const Captured c = run_and_capture({exe.string(), "--emit-schema", "inputs"});
  if (c.exit_code != 0) return std::nullopt;
  std::vector<StageTool::Input> inputs;
  try {
    for (const auto& in : YAML::Load(c.out)["inputs"])  // JSON is YAML
      inputs.push_back({in["name"].as<std::string>(), in["required"].as<bool>(), in["gathered"].as<bool>()});
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
  return inputs;
}

}  // namespace

namespace {

/// Opens a segment of a stage's log: the stage appends to log.txt, so a stage resumed after a
/// time limit keeps every segment's lines, each under its own header.
void begin_log_segment(const fs::path& log, const std::string& resumed) {
  std::ofstream(log, std::ios::app) << fmt::format("== tidepile: segment started {}{} ==\n", utc_now_text(),
                                                   resumed.empty() ? "" : ", " + resumed);
}

/// "resumed from step N" when `workdir` holds a checkpoint to continue from, "" otherwise (the step
/// is the engine's /state/step, or a stand-in stage's /step).
std::string resume_point(const fs::path& workdir) {
  if (!Store::holds_checkpoint(workdir)) return "";
  for (const auto& e : fs::directory_iterator(workdir)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 14 || name.compare(name.size() - 14, 14, ".checkpoint.h5") != 0) continue;
    try {
      const artifact::Reader r(e.path());
      if (r.has("/state/step")) return fmt::format("resumed from step {}", r.vector<std::int64_t>("/state/step")(0));
      if (r.has("/step")) return fmt::format("resumed from step {}", r.scalar("/step"));
    } catch (const Error&) {
      break;  // the stage itself says what it makes of a checkpoint it cannot read
    }
  }
  return "resumed from its checkpoint";
}

}  // namespace

void Runner::check_inputs() {
  for (const auto& decl : workflow_.stages) {
    const StageTool& t = tool(decl.run);
    if (!t.inputs) continue;
    const auto refuse = [&](const std::string& key, const std::string& found, const std::string& expected) {
      throw InputError(InputProblem{fmt::format("{}:{}", workflow_.source, decl.line), "stages." + decl.name + key,
                                    found, expected});
    };
    std::vector<std::string> names;
    std::string listed;
    for (const auto& in : *t.inputs) {
      names.push_back(in.name);
      listed += (listed.empty() ? "" : ", ") + in.name;
    }
    for (const auto& [name, ref] : decl.inputs) {
      const auto it = std::find_if(t.inputs->begin(), t.inputs->end(), [&](const auto& in) { return in.name == name; });
      if (it == t.inputs->end()) {
        const auto near = closest_name(name, names);
        refuse(".inputs." + name, "an input tidepile-" + decl.run + " does not take",
               near ? "one of its inputs (did you mean '" + *near + "'?)" : "one of its inputs: " + listed);
      }
      if (ref.gather && !it->gathered)
        refuse(".inputs." + name, "{gather: " + ref.stage + "}", "a single input: '" + name + "' does not gather");
    }
    for (const auto& in : *t.inputs)
      if (in.required && !decl.inputs.count(in.name))
        refuse(".inputs", "no input '" + in.name + "'", "the inputs tidepile-" + decl.run + " requires");
  }
}

const StageTool& Runner::tool(const std::string& run) {
  if (const auto it = tools_.find(run); it != tools_.end()) return it->second;
  const std::string name = "tidepile-" + run;
  for (const auto& dir : search_path(options_.stage_path)) {
    const fs::path exe = dir / name;
    if (::access(exe.c_str(), X_OK) != 0) continue;
    const Captured version = run_and_capture({exe.string(), "--version"});
    if (version.exit_code != 0) continue;
    StageTool t{exe, first_line(version.out), code_line(version.out), true};
    t.writes_artifact = run_and_capture({exe.string(), "--emit-schema", "artifact"}).exit_code == 0;
    t.resumable = run_and_capture({exe.string(), "--resume", "--version"}).exit_code == 0;
    t.inputs = declared_inputs(exe);
    return tools_[run] = t;
  }
  const StageDecl* decl = nullptr;
  for (const auto& s : workflow_.stages)
    if (s.run == run) decl = &s;
  throw InputError(InputProblem{fmt::format("{}:{}", workflow_.source, decl ? decl->line : 0),
                                decl ? "stages." + decl->name + ".run" : "run", "'" + run + "'",
                                "a stage whose executable " + name + " is installed (next to tidepile or on PATH)"});
}

const std::string& Runner::canonical_params(std::size_t i) {
  if (const auto it = params_.find(i); it != params_.end()) return it->second;
  const Instance& inst = graph_.instances[i];
  const fs::path block = store_.root() / "tmp" / fmt::format("params-{}-{}.yaml", ::getpid(), i);
  write_text_file(block, block_yaml(inst.params));
  const Captured c = run_and_capture({tool(inst.run).exe.string(), "--print-params", "--config", block.string()});
  fs::remove(block);
  if (c.exit_code != 0) {
    const StageDecl* decl = workflow_.find(inst.stage);
    std::string why = last_lines(c.err, 3);
    const auto at = why.find(block.string());
    if (at != std::string::npos) why.replace(at, block.string().size(), "params");
    throw InputError(InputProblem{fmt::format("{}:{}", workflow_.source, decl->line),
                                  "stages." + inst.stage + ".params", why,
                                  "parameters tidepile-" + inst.run + " accepts"});
  }
  return params_[i] = c.out;
}

std::optional<std::map<std::string, std::string>> Runner::input_hashes(std::size_t i,
                                                                       const std::vector<Outcome>& outcomes,
                                                                       std::string& pending) {
  std::map<std::string, std::string> hashes;
  const Instance& inst = graph_.instances[i];
  for (const auto& [name, up] : inst.input_instances) {
    const Outcome& o = outcomes[up];
    if (o.status == Status::failed || o.status == Status::skipped) {
      pending = "failed:" + graph_.instances[up].label();
      return std::nullopt;
    }
    if (o.status != Status::cached && o.status != Status::ran) {
      pending = fmt::format("input {} is rebuilt by {}", name, graph_.instances[up].label());
      return std::nullopt;
    }
    hashes[name] = store_.meta(o.key)->output_hash;
  }
  for (const auto& [name, file] : inst.input_files) {
    if (!fs::exists(file)) {
      const StageDecl* decl = workflow_.find(inst.stage);
      throw InputError(InputProblem{fmt::format("{}:{}", workflow_.source, decl->line),
                                    "stages." + inst.stage + ".inputs." + name, file.string() + " (missing)",
                                    "an existing input file"});
    }
    hashes[name] = file_hash(file);
  }
  return hashes;
}

EntryMeta Runner::ingredients(std::size_t i, const std::map<std::string, std::string>& hashes) {
  const Instance& inst = graph_.instances[i];
  EntryMeta m;
  m.executable = "tidepile-" + inst.run;
  m.version = tool(inst.run).version;
  m.code = tool(inst.run).code;
  m.params_yaml = canonical_params(i);
  m.input_hashes = hashes;
  m.label = inst.label();
  m.key = cache_key(m);
  return m;
}

bool Runner::usable(const std::string& key, const std::string& label) {
  if (verified_.count(key)) return true;
  if (!store_.has(key)) return false;
  if (const std::string why = store_.broken(key); !why.empty()) {
    spdlog::warn("store entry of {} is broken: {}; it is rebuilt", label, why);
    store_.remove(key);
    return false;
  }
  verified_.insert(key);
  store_.touch(key);  // used by a live run: gc keeps it
  return true;
}

std::string Runner::reason_for(std::size_t i, const EntryMeta& now) const {
  const Instance& inst = graph_.instances[i];
  if (options_.force.count(inst.stage)) return "forced (--force " + inst.stage + ")";
  const auto it = previous_.find(inst.label());
  if (it == previous_.end()) return "new";
  const EntryMeta& before = it->second;
  if (before.code != now.code)
    return "code changed (" + before.version + " -> " + now.version +
           (before.version == now.version ? ", same label, other code" : "") + ")";
  if (before.params_yaml != now.params_yaml) return "parameters changed";
  for (const auto& [name, hash] : now.input_hashes)
    if (!before.input_hashes.count(name) || before.input_hashes.at(name) != hash) return "input changed (" + name + ")";
  return "not in the store (removed by gc?)";
}

std::vector<Outcome> Runner::plan() {
  check_inputs();
  std::vector<Outcome> outcomes(graph_.instances.size());
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    std::string pending;
    const auto hashes = input_hashes(i, outcomes, pending);
    if (!hashes) {
      outcomes[i].reason = pending;
      canonical_params(i);  // still validate the parameters now
      continue;
    }
    const EntryMeta m = ingredients(i, *hashes);
    outcomes[i].key = m.key;
    if (usable(m.key, graph_.instances[i].label()) && !options_.force.count(graph_.instances[i].stage)) {
      const EntryMeta published = *store_.meta(m.key);  // output.h5, or stdout.txt for a stage without an artifact
      outcomes[i] = {
          Status::cached, "cached", m.key, published.wall_time_s, store_.entry(m.key) / published.output_file, ""};
    } else {
      outcomes[i].reason = reason_for(i, m);
    }
  }
  return outcomes;
}

double Runner::expected_s(std::size_t i) const {
  const Instance& inst = graph_.instances[i];
  if (const auto it = previous_.find(inst.label()); it != previous_.end()) return it->second.wall_time_s;
  const auto median = stage_median_s_.find(inst.stage);
  return median != stage_median_s_.end() ? median->second : NAN;
}

Runner::CostEstimate Runner::estimate(const std::vector<Outcome>& plan) const {
  CostEstimate e;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (plan[i].status == Status::cached) continue;
    ++e.to_run;
    const double s = expected_s(i);
    std::isfinite(s) ? void(e.stage_s += s) : void(++e.unknown);
  }
  return e;
}

RunSnapshot Runner::snapshot(const std::vector<std::size_t>& waiting, std::size_t slots, double elapsed_s) const {
  RunSnapshot snap;
  snap.slots = slots;
  snap.elapsed_s = elapsed_s;
  const auto now = std::chrono::steady_clock::now();
  for (const auto& [i, workdir] : workdirs_) {
    RunningStage r;
    r.label = graph_.instances[i].label();
    r.log = workdir / "log.txt";
    r.elapsed_s = std::chrono::duration<double>(now - started_at_.at(i)).count();
    r.expected_s = expected_s(i);
    r.latest = latest_progress(r.log);
    r.latest_age_s = seconds_since_written(r.log);
    snap.running.push_back(std::move(r));
  }
  for (const std::size_t i : waiting) {
    ++snap.waiting;
    if (likely_cached_.count(i)) continue;
    const double s = expected_s(i);
    std::isfinite(s) ? void(snap.waiting_s += s) : void(++snap.waiting_unknown);
  }
  return snap;
}

Job Runner::make_job(std::size_t i, const fs::path& workdir, const std::vector<Outcome>& outcomes) {
  const Instance& inst = graph_.instances[i];
  const StageTool& t = tool(inst.run);
  write_text_file(workdir / "params.yaml", block_yaml(inst.params));
  const int total = options_.threads > 0 ? options_.threads : static_cast<int>(std::thread::hardware_concurrency());
  Job job;
  job.instance = i;
  job.stage = inst.stage;
  job.key = building_.at(i).key;
  job.workdir = workdir;
  job.threads = inst.threads > 0 ? inst.threads : std::max(1, total / static_cast<int>(options_.jobs));
  job.argv = {t.exe.string(), "--config", (workdir / "params.yaml").string(), "--threads", std::to_string(job.threads)};
  if (t.writes_artifact) job.argv.insert(job.argv.end(), {"--out", (workdir / "output.h5").string()});
  if (t.resumable) job.argv.emplace_back("--resume");
  for (const auto& [name, up] : inst.input_instances)
    job.argv.push_back("--in=" + name + "=" + outcomes[up].output.string());
  for (const auto& [name, file] : inst.input_files) job.argv.push_back("--in=" + name + "=" + file.string());
  job.stdout_file = workdir / "stdout.txt";
  job.stderr_file = workdir / "log.txt";
  job.memory_mb = inst.batch.memory_mb;
  job.time_limit_s = inst.batch.time_limit_s;
  return job;
}

void Runner::finish(std::size_t i, const Completion& done, std::vector<Outcome>& outcomes) {
  const Instance& inst = graph_.instances[i];
  const fs::path workdir = workdirs_.at(i);
  EntryMeta meta = building_.at(i);
  Outcome& o = outcomes[i];
  o.wall_s = done.wall_s;
  const bool artifact = tool(inst.run).writes_artifact;
  const fs::path produced = workdir / (artifact ? "output.h5" : "stdout.txt");
  // A stage without an artifact prints its result: an empty stdout.txt is a lost one (a full disk).
  const bool produced_something = fs::exists(produced) && (artifact || fs::file_size(produced) > 0);
  std::string publish_error;
  if (done.exit_code == 0 && produced_something) {
    meta.output_hash = artifact ? artifact::content_hash(produced) : sha256_file(produced);
    meta.output_file = produced.filename().string();
    // the stage's own account: a resumed stage's counts its earlier segments, and a batch job's
    // done.wall_s would include its time in the queue
    const double own_s = artifact ? artifact::Reader(produced).provenance().wall_time_s : 0.0;
    meta.wall_time_s = own_s > 0 ? own_s : done.wall_s;
    o.wall_s = meta.wall_time_s;  // as a cached instance reports it (the campaign table's run time)
    try {
      store_.publish(workdir, meta);
    } catch (const Error& e) {
      publish_error = e.what();
    }
  }
  if (done.exit_code == 0 && produced_something && publish_error.empty()) {
    o.status = Status::ran;
    o.output = store_.entry(meta.key) / (artifact ? "output.h5" : "stdout.txt");
  } else {
    o.status = Status::failed;
    o.message = !publish_error.empty() ? "its result could not be stored: " + publish_error
                : done.exit_code == 0  ? "exited 0 without writing its output (or wrote an empty one)"
                                       : last_lines(read_text_file(workdir / "log.txt").value_or(""), 4);
    if (!done.ended_as.empty()) o.message = "ended " + done.ended_as + (o.message.empty() ? "" : ": " + o.message);
    fs::create_directories(run_dir() / "logs");
    fs::copy_file(workdir / "log.txt", run_dir() / "logs" / (inst.label() + ".log"),
                  fs::copy_options::overwrite_existing);
    // a stage killed (time limit, out of memory) or failed after a checkpoint continues from it
    // next time; one that failed before any starts afresh
    if (!tool(inst.run).resumable || !Store::holds_checkpoint(workdir)) fs::remove_all(workdir);
  }
  locks_.erase(i);
  workdirs_.erase(i);
  started_at_.erase(i);
  building_.erase(i);
}

bool Runner::resubmit_after_batch_stop(const Completion& done, Executor& executor, std::vector<Outcome>& outcomes) {
  const std::size_t i = done.instance;
  const Instance& inst = graph_.instances[i];
  const auto said = [&done](const char* state) { return done.ended_as.find(state) != std::string::npos; };
  // A time limit stops it again unless it goes on from a checkpoint; a lost node or a preemption
  // was not the stage's doing, and it starts afresh where it has none.
  const bool checkpointed = tool(inst.run).resumable && Store::holds_checkpoint(workdirs_.at(i));
  const bool worth_it = said("TIMEOUT") ? checkpointed : said("NODE_FAIL") || said("PREEMPTED") || said("BOOT_FAIL");
  if (!worth_it || resubmitted_[i] >= inst.batch.resubmits) return false;
  ++resubmitted_[i];
  spdlog::warn("{} ended {}: submitted again{} ({} of {})", inst.label(), done.ended_as,
               checkpointed ? " from its checkpoint" : "", resubmitted_[i], inst.batch.resubmits);
  begin_log_segment(workdirs_.at(i) / "log.txt", resume_point(workdirs_.at(i)));
  executor.start(make_job(i, workdirs_.at(i), outcomes));
  return true;
}

void Runner::keep_if_finished(const Completion& done, std::vector<Outcome>& outcomes) {
  if (done.instance == Completion::none || done.exit_code != 0) return;
  finish(done.instance, done, outcomes);
  spdlog::info("{} {} as the run was stopped", to_string(outcomes[done.instance].status),
               graph_.instances[done.instance].label());
}

namespace {
/// The instances, those furthest down the graph first (in graph order among equals): when a slot
/// frees, a finished run's analysis goes before the next campaign run starts, so a campaign's rows
/// complete one by one instead of all at its end.
std::vector<std::size_t> deepest_first(const Graph& graph) {
  std::vector<int> depth(graph.instances.size(), 0);
  for (std::size_t i = 0; i < graph.instances.size(); ++i)  // inputs come before their consumers
    for (const auto& [name, up] : graph.instances[i].input_instances) depth[i] = std::max(depth[i], depth[up] + 1);
  std::vector<std::size_t> order(graph.instances.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&depth](std::size_t a, std::size_t b) { return depth[a] > depth[b]; });
  return order;
}
}  // namespace

void Runner::clean_stale_workdirs() const {
  for (const auto& e : fs::directory_iterator(store_.root() / "tmp")) {
    if (adoptable_.count(e.path()) > 0) continue;  // a batch job of an earlier runner's, to adopt
    const std::string name = e.path().filename().string();
    const auto dot = name.find('.');
    const auto dot2 = name.find('.', dot + 1);
    if (dot == std::string::npos || dot2 == std::string::npos) continue;
    const int pid = std::atoi(name.substr(dot + 1, dot2 - dot - 1).c_str());
    if (pid > 0 && ::kill(pid, 0) != 0 && errno == ESRCH) fs::remove_all(e.path());
  }
}

std::vector<Outcome> Runner::run(Executor& executor) {
  probe_writable(store_.root() / "tmp" / "probe");  // a read-only store fails now, not after a stage
  check_inputs();  // a misspelt input fails now, not when its stage starts after its upstream
  install_interrupt_handlers();
  for (const auto& [key, workdir] : executor.adoptable()) adoptable_.insert(workdir);
  clean_stale_workdirs();
  const std::size_t n = graph_.instances.size();
  std::vector<Outcome> outcomes(n);
  std::vector<std::size_t> waiting = deepest_first(graph_);
  Progress clock("tidepile", 0.0);
  const auto interval = std::chrono::duration<double>(options_.progress_interval_s);
  // for the ETA, looked up once: an instance whose last run's entry is still in the store will
  // most likely be served from it
  for (std::size_t i = 0; i < n; ++i)
    if (const auto it = previous_.find(graph_.instances[i].label());
        it != previous_.end() && !it->second.key.empty() && store_.has(it->second.key))
      likely_cached_.insert(i);
  while (!waiting.empty() || executor.running() > 0) {
    bool progressed = false;
    for (auto it = waiting.begin(); it != waiting.end();) {
      const std::size_t i = *it;
      std::string pending;
      const auto hashes = input_hashes(i, outcomes, pending);
      if (!hashes && pending.rfind("failed:", 0) == 0) {
        outcomes[i] = {Status::skipped, "input from " + pending.substr(7) + " failed", "", 0, {}, ""};
        it = waiting.erase(it);
        progressed = true;
        continue;
      }
      if (!hashes) {
        ++it;
        continue;
      }
      EntryMeta m = ingredients(i, *hashes);
      const bool forced = options_.force.count(graph_.instances[i].stage) > 0;
      if (!forced && usable(m.key, graph_.instances[i].label())) {
        outcomes[i] = {
            Status::cached, "cached", m.key, store_.meta(m.key)->wall_time_s, store_.entry(m.key) / "output.h5", ""};
        if (!tool(graph_.instances[i].run).writes_artifact) outcomes[i].output = store_.entry(m.key) / "stdout.txt";
        it = waiting.erase(it);
        progressed = true;
        continue;
      }
      if (executor.running() >= executor.slots()) {
        ++it;
        continue;
      }
      Store::Lock lock = store_.try_lock(m.key);
      if (!lock.held()) {  // another runner is building this key: wait for its entry
        ++it;
        continue;
      }
      if (store_.has(m.key) && !forced) continue;  // it finished meanwhile: cached on the next pass
      outcomes[i].key = m.key;
      outcomes[i].reason = reason_for(i, m);
      const auto adopted = forced ? std::nullopt : executor.adoptable_workdir(m.key);
      const fs::path workdir = adopted                                   ? *adopted
                               : tool(graph_.instances[i].run).resumable ? store_.prepare_resume_dir(m.key, forced)
                                                                         : store_.make_workdir(m.key);
      workdirs_[i] = workdir;
      started_at_[i] = std::chrono::steady_clock::now();
      building_[i] = m;
      locks_[i] = std::move(lock);
      const std::string resumed = forced || adopted ? "" : resume_point(workdir);
      if (!adopted) begin_log_segment(workdir / "log.txt", resumed);
      executor.start(make_job(i, workdir, outcomes));
      spdlog::info("{} {} ({}); log: {}", adopted ? "adopt" : "start", graph_.instances[i].label(),
                   adopted           ? "its batch job from an earlier run is still queued, running or done"
                   : resumed.empty() ? outcomes[i].reason
                                     : resumed,
                   (workdir / "log.txt").string());
      it = waiting.erase(it);
      progressed = true;
    }
    if (interrupted()) break;
    if (executor.running() > 0 && (!progressed || executor.running() >= executor.slots() || waiting.empty())) {
      const Completion done = executor.wait_any(interval);
      if (interrupted()) {
        keep_if_finished(done, outcomes);
        break;
      }
      if (done.instance == Completion::none) {  // time for a progress report, or a signal
        if (options_.on_progress) options_.on_progress(snapshot(waiting, executor.slots(), clock.elapsed_s()));
        continue;
      }
      if (resubmit_after_batch_stop(done, executor, outcomes)) continue;
      finish(done.instance, done, outcomes);
      const Outcome& o = outcomes[done.instance];
      const RunSnapshot now = snapshot(waiting, executor.slots(), clock.elapsed_s());
      spdlog::info("{} {} in {:.1f} s  [{} running, {} waiting, wall {}, {}]", to_string(o.status),
                   graph_.instances[done.instance].label(), done.wall_s, executor.running(), waiting.size(),
                   format_duration(clock.elapsed_s()), now.eta_text());
      if (options_.on_progress) options_.on_progress(now);
      if (o.status == Status::failed)
        spdlog::error("{} failed:\n{}", graph_.instances[done.instance].label(), o.message);
    } else if (!progressed && !waiting.empty()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));  // another runner holds a lock we need
    }
  }
  if (interrupted()) {
    for (const Completion& ended : executor.terminate_all()) keep_if_finished(ended, outcomes);
    for (const auto& [i, dir] : workdirs_)  // a checkpoint stays for the next run to continue from
      if (!tool(graph_.instances[i].run).resumable || !Store::holds_checkpoint(dir)) fs::remove_all(dir);
    // what finished is published (manifest, outputs/, campaign table: the rest as "will run"),
    // so a campaign stopped part-way can be read and plotted
    write_records(outcomes);
    throw Error(ExitCode::interrupted,
                "interrupted: finished stages are kept in the store and listed in " + run_dir().string() +
                    " (manifest.yaml, outputs/, campaign table); run again to resume (a stage that checkpoints"
                    " continues from its last checkpoint)");
  }
  write_records(outcomes);
  return outcomes;
}

void Runner::write_records(const std::vector<Outcome>& outcomes) const {
  const fs::path dir = run_dir();
  fs::create_directories(dir);
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "workflow" << YAML::Value << workflow_.source;
  out << YAML::Key << "instances" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const Outcome& o = outcomes[i];
    out << YAML::BeginMap << YAML::Key << "label" << YAML::Value << graph_.instances[i].label();
    out << YAML::Key << "stage" << YAML::Value << graph_.instances[i].stage;
    out << YAML::Key << "status" << YAML::Value << to_string(o.status);
    out << YAML::Key << "key" << YAML::Value << o.key;
    out << YAML::Key << "wall_s" << YAML::Value << o.wall_s;
    // relative to the manifest, so that a store copied or seen through another mount resolves
    const std::string output = o.output.empty() ? std::string() : fs::relative(o.output, dir).string();
    out << YAML::Key << "output" << YAML::Value << output << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  write_text_file(dir / "manifest.yaml", std::string(out.c_str()) + "\n");
  publish_link_tree(outcomes);
  if (!graph_.matrix_points.empty() && !workflow_.matrix.empty()) write_campaign_table(outcomes);
  write_run_index(outcomes);
}

namespace {

/// The pid in a name "<prefix>PID-N" (0 when it has none).
long pid_in(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0) return 0;
  return std::strtol(name.c_str() + prefix.size(), nullptr, 10);
}

}  // namespace

void Runner::publish_link_tree(const std::vector<Outcome>& outcomes) const {
  // Human-readable view: outputs/<stage>/<axis=value,...>.h5 -> the store entry's artifact, and
  // <name>.d/ -> the whole entry (logs, sidecars, a report's figures and index.html). Built whole
  // in outputs.d-PID-N, then `outputs`, a symlink, is switched to it by one rename, so two runners
  // finishing together never see a half tree; links are relative, so a copied store still resolves.
  static std::atomic<int> trees{0};
  const fs::path dir = run_dir();
  const std::string prefix = "outputs.d-";
  const std::string tree = fmt::format("{}{}-{}", prefix, ::getpid(), trees++);
  const fs::path final_root = dir / "outputs";
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (outcomes[i].output.empty()) continue;
    const Instance& inst = graph_.instances[i];
    const fs::path where = fs::path(inst.stage) / inst.point_name();
    const fs::path link = dir / tree / (where.string() + outcomes[i].output.extension().string());
    fs::create_directories(link.parent_path());
    const fs::path seen_from = (final_root / where).parent_path();
    fs::create_symlink(fs::relative(outcomes[i].output, seen_from), link);
    fs::create_directory_symlink(fs::relative(outcomes[i].output.parent_path(), seen_from),
                                 dir / tree / (where.string() + ".d"));
  }
  fs::create_directories(dir / tree);
  if (fs::is_directory(final_root) && !fs::is_symlink(final_root)) fs::remove_all(final_root);  // an older store's
  const fs::path swap = dir / fmt::format("outputs.lnk-{}-{}", ::getpid(), trees++);
  fs::create_directory_symlink(tree, swap);
  fs::rename(swap, final_root);
  // Trees no link points to: this runner's earlier ones and those of runners no longer alive.
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const long pid = pid_in(name, prefix);
    if (pid == 0 || name == tree) continue;
    if (pid == ::getpid() || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)) {
      std::error_code ignored;
      fs::remove_all(e.path(), ignored);
    }
  }
}

namespace {

/// The campaign table: one row per matrix point; per stage its status, run time, then the union
/// over its artifacts of their error estimates and the scalars under /summary.
struct CampaignTable {
  struct Column {
    std::string name, unit;
    std::vector<double> values;  ///< NaN where the artifact lacks it
  };
  struct StageColumns {
    std::string stage;
    std::vector<std::string> status;
    std::vector<double> wall_time_s;
    std::vector<Column> columns;
    bool varies = false;  ///< the stage depends on a matrix axis (else one value fills each column)
  };
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  std::vector<StageColumns> stages;
};

std::string dataset_name(const std::string& column) {
  std::string out = column;
  std::replace(out.begin(), out.end(), '/', '.');
  return out;
}

std::string csv_value(double v) { return std::isnan(v) ? std::string() : fmt::format("{}", v); }

void write_campaign_csv(const CampaignTable& table, const fs::path& dir) {
  // campaign.csv: a row per matrix point, with the columns of the stages that depend on the axes;
  // a stage that depends on none would repeat its values down the table (and a reader take it for
  // "the axis has no effect"): its values are written once, to campaign-shared.csv.
  std::string csv, shared = "stage,column,unit,value\n";
  for (const auto& [axis, column] : table.axes) csv += axis + ",";
  for (const auto& sc : table.stages) {
    if (!sc.varies) {
      shared += fmt::format("{},status,,{}\n{},wall_time_s,s,{}\n", sc.stage, sc.status[0], sc.stage,
                            csv_value(sc.wall_time_s[0]));
      for (const auto& c : sc.columns)
        shared += fmt::format("{},{},{},{}\n", sc.stage, dataset_name(c.name), c.unit, csv_value(c.values[0]));
      continue;
    }
    csv += sc.stage + ".status," + sc.stage + ".wall_time_s [s],";
    for (const auto& c : sc.columns) csv += fmt::format("{}.{} [{}],", sc.stage, dataset_name(c.name), c.unit);
  }
  csv.back() = '\n';
  for (std::size_t row = 0; row < table.axes.front().second.size(); ++row) {
    for (const auto& [axis, column] : table.axes) csv += column[row] + ",";
    for (const auto& sc : table.stages) {
      if (!sc.varies) continue;
      csv += fmt::format("{},{},", sc.status[row], csv_value(sc.wall_time_s[row]));
      for (const auto& c : sc.columns) csv += csv_value(c.values[row]) + ",";
    }
    csv.back() = '\n';
  }
  write_text_file(dir / "campaign.csv", csv);
  write_text_file(dir / "campaign-shared.csv", shared);
}

}  // namespace

const artifact::Layout& campaign_layout() {
  using artifact::DType;
  static const artifact::Layout layout = [] {
    artifact::Layout l = artifact::with_rows(
        artifact::Layout{
            "tidepile.campaign",
            1,
            "A campaign's table: one row per matrix point (the runner's campaign.csv as HDF5)",
            {{"/axes/*", DType::str, {-1}, "", "matrix axis values, one per row"},
             {"/stages/*/status", DType::str, {-1}, "", "ran, cached, FAILED, skipped"},
             {"/stages/*/wall_time_s", DType::f64, {-1}, "s", "run time of the instance serving the row"},
             {"/stages/*/values/*",
              DType::f64,
              {-1},
              "see attribute column_unit",
              "an error estimate or a /summary scalar of the stage's artifact; attributes name and column_unit"}}},
        {{"/axes/*", "points"}, {"/stages/*/", "points"}});
    for (auto& spec : l.datasets) spec.nan_means_unknown = spec.dtype == DType::f64;  // a stage that did not run
    return l;
  }();
  return layout;
}

namespace {

/// (unit, value) as the campaign table gives it: angles in degrees, as the paper and the stages'
/// own *_deg summaries do, so that no column in rad stands beside one in deg.
std::pair<std::string, double> in_table_units(const std::string& unit, double value) {
  if (unit == "rad") return {"deg", value * 180.0 / M_PI};
  return {unit, value};
}

}  // namespace

void Runner::write_campaign_table(const std::vector<Outcome>& outcomes) const {
  std::map<std::size_t, std::map<std::string, std::pair<std::string, double>>>
      values;  // instance -> name -> (unit, value)
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    if (outcomes[i].output.extension() != ".h5" || !fs::exists(outcomes[i].output)) continue;
    const artifact::Reader reader(outcomes[i].output);
    for (const auto& e : reader.provenance().error_estimates) values[i][e.name] = in_table_units(e.unit, e.value);
    for (const auto& [name, value] : reader.scalars_below("/summary"))
      values[i]["summary/" + name] = in_table_units(reader.attribute_string("/summary/" + name, "unit"), value);
  }
  CampaignTable table;
  for (const auto& axis : workflow_.matrix) {
    std::vector<std::string> column;
    for (const auto& point : graph_.matrix_points) column.push_back(point.at(axis.name));
    table.axes.emplace_back(axis.name, std::move(column));
  }
  for (const auto& stage : graph_.stage_order) {
    CampaignTable::StageColumns sc{stage, {}, {}, {}};
    for (const auto i : graph_.instances_of(stage))
      for (const auto& [name, uv] : values[i])
        if (std::none_of(sc.columns.begin(), sc.columns.end(), [&](const auto& c) { return c.name == name; }))
          sc.columns.push_back({name, uv.first, {}});
    std::set<std::size_t> serving;
    for (const auto& point : graph_.matrix_points) {
      const std::size_t i = graph_.instance_for(stage, point);
      serving.insert(i);
      sc.status.push_back(to_string(outcomes[i].status));
      sc.wall_time_s.push_back(outcomes[i].wall_s);
      for (auto& c : sc.columns) {
        const auto it = values[i].find(c.name);
        c.values.push_back(it == values[i].end() ? std::nan("") : it->second.second);
      }
    }
    // a stage that depends on an axis keeps its columns in the rows even where one instance serves
    // them all (a one-point shard, --only): only an axis-free stage's go to campaign-shared.csv
    sc.varies = serving.size() > 1 || !graph_.instances[*serving.begin()].binding.empty();
    table.stages.push_back(std::move(sc));
  }
  write_campaign_csv(table, run_dir());
  artifact::Writer h5(run_dir() / "campaign.h5", campaign_layout());
  for (const auto& [axis, column] : table.axes) h5.write_strings("/axes/" + axis, column);
  for (const auto& sc : table.stages) {
    const std::string g = "/stages/" + sc.stage + "/";
    h5.write_strings(g + "status", sc.status);
    h5.write(g + "wall_time_s", sc.wall_time_s);
    for (const auto& c : sc.columns) {
      const std::string path = g + "values/" + dataset_name(c.name);
      h5.write(path, c.values);
      h5.write_attribute(path, "name", c.name);
      h5.write_attribute(path, "column_unit", c.unit);
    }
  }
  artifact::Provenance p;
  p.producer = "tidepile";
  p.parameters_yaml = "workflow: " + workflow_.source + "\n";
  h5.commit(p);
}

}  // namespace tidepile::workflow
