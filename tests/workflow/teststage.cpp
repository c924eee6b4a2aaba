// tidepile-teststage: a stand-in stage for the runner's tests. It follows the stage conventions
// (it is built on cli::run_stage) and writes a one-number artifact: its `value` plus the values
// of its inputs, so a test can see what ran with what. With `steps` it works in steps of `step_s`
// of wall time, checkpointing after each, and continues from its checkpoint with --resume. With
// TIDEPILE_TESTSTAGE_STOP_RUNNER set in its environment it stops its parent (SIGSTOP) once its
// output is written, so that a test can signal the runner before it has seen the stage end.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>
#include <vector>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/progress.hpp"
#include "tidepile/restart/restart_state.hpp"

using namespace tidepile;

#ifdef TIDEPILE_TESTSTAGE_CODELIB
// tidepile-codestage only: a library whose source the code-identity test edits and rebuilds.
double codelib_offset();
#endif

namespace {

const artifact::Layout& layout() {
  static const artifact::Layout l{
      "tidepile.teststage", 1, "test artifact", {{"/value", artifact::DType::f64, {}, "1", "value"}}};
  return l;
}

const artifact::Layout& checkpoint_layout() {
  static const artifact::Layout l{"tidepile.teststage_checkpoint",
                                  1,
                                  "test checkpoint",
                                  {restart::stamp_dataset(), {"/step", artifact::DType::f64, {}, "1", "steps done"}}};
  return l;
}

/// `steps` steps of `step_s`, a checkpoint and a progress line (as the real stages log them)
/// after each; --resume continues after the last one.
void work_in_steps(cli::StageContext& ctx) {
  const auto steps = ctx.params.integer("steps");
  const double step_s = ctx.params.real("step_s");
  const std::filesystem::path checkpoint = restart::checkpoint_path(ctx.output);
  Progress progress(ctx.spec.executable(), static_cast<double>(steps) * step_s, std::chrono::seconds(0));
  std::int64_t done = 0;
  if (ctx.extra.count("--resume") && std::filesystem::exists(checkpoint)) {
    const artifact::Reader r(checkpoint, checkpoint_layout());
    ctx.resume(restart::read_stamp(r), checkpoint);
    done = static_cast<std::int64_t>(r.scalar("/step"));
    spdlog::info("resuming at step {} of {}", done, steps);
    progress.resume(0.0, static_cast<double>(done) * step_s);
  }
  for (; done < steps; ++done) {
    std::this_thread::sleep_for(std::chrono::duration<double>(step_s));
    artifact::Writer w(checkpoint, checkpoint_layout());
    w.write_scalar("/step", static_cast<double>(done + 1));
    restart::commit_checkpoint(w, ctx.checkpoint_stamp());
    progress.update(static_cast<double>(done + 1) * step_s);
  }
  std::filesystem::remove(checkpoint);
}

void run(cli::StageContext& ctx) {
  if (ctx.params.flag("fail")) throw InputError("teststage asked to fail (fail=true)");
  // memory actually touched, page by page, so that a batch system's limit sees it
  std::vector<char> held(static_cast<std::size_t>(ctx.params.real("hold_mb") * 1024 * 1024));
  for (std::size_t at = 0; at < held.size(); at += 4096) held[at] = 1;
  std::this_thread::sleep_for(std::chrono::duration<double>(ctx.params.real("sleep_s")));
  work_in_steps(ctx);
  double value = ctx.params.real("value");
#ifdef TIDEPILE_TESTSTAGE_CODELIB
  value += codelib_offset();
#endif
  for (const auto& [name, path] : ctx.inputs) value += artifact::Reader(path, layout()).scalar("/value");
  if (!ctx.gathered("g").empty()) spdlog::info("gathered: {}", ctx.gathered("g").size());
  artifact::Writer w(ctx.output, layout());
  w.write_scalar("/value", value);
  w.commit(ctx.provenance({{"made_up_error", 1e-3 * value, "1", "a stand-in error estimate"},
                           {"made_up_tilt", 0.5 * value, "rad", "a stand-in angle (tables give angles in degrees)"}}));
  // outside the parameters, so that the stage's cache key does not depend on it
  if (std::getenv("TIDEPILE_TESTSTAGE_STOP_RUNNER") != nullptr) ::kill(::getppid(), SIGSTOP);
}

}  // namespace

int main(int argc, char** argv) {
  cli::ParamTable t;
  t.real("value", "1", 1.0, "number added to the inputs' values")
      .real("sleep_s", "s", 0.0, "wall time to sleep before writing", cli::non_negative())
      .integer("steps", "1", 0, "steps of step_s to work in, checkpointed (resumable with --resume)",
               cli::non_negative())
      .real("step_s", "s", 0.1, "wall time of one step", cli::non_negative())
      .flag("fail", false, "exit 2 instead of writing")
      .real("hold_mb", "MiB", 0.0, "memory to fill and hold while it works", cli::non_negative())
      .text("tag", "", "free text, only to make instances differ");
#ifdef TIDEPILE_TESTSTAGE_CODELIB
  const char* name = "codestage";
#else
  const char* name = "teststage";
#endif
  const cli::StageSpec spec{
      name,
      "Stand-in stage for tests",
      "Adds its value to its inputs' values.",
      t,
      {{"a", "tidepile.teststage", "first input", false},
       {"b", "tidepile.teststage", "second input", false},
       {"g", "tidepile.teststage", "gathered inputs", false, true}},
      &layout(),
      "teststage.h5",
      {{"--resume", "", "Continue from <out>.checkpoint.h5 if it exists (same parameters and inputs)", true}}};
  return cli::run_stage(argc, argv, spec, run);
}
