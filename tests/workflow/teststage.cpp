// tidepile-teststage: a stand-in stage for the runner's tests. It follows the stage conventions
// (it is built on cli::run_stage) and writes a one-number artifact: its `value` plus the values
// of its inputs, so a test can see what ran with what.
#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/error.hpp"

using namespace tidepile;

namespace {

const artifact::Layout& layout() {
  static const artifact::Layout l{
      "tidepile.teststage", 1, "test artifact", {{"/value", artifact::DType::f64, {}, "1", "value"}}};
  return l;
}

void run(cli::StageContext& ctx) {
  if (ctx.params.flag("fail")) throw InputError("teststage asked to fail (fail=true)");
  std::this_thread::sleep_for(std::chrono::duration<double>(ctx.params.real("sleep_s")));
  double value = ctx.params.real("value");
  for (const auto& [name, path] : ctx.inputs) value += artifact::Reader(path, layout()).scalar("/value");
  if (!ctx.gathered("g").empty()) spdlog::info("gathered: {}", ctx.gathered("g").size());
  artifact::Writer w(ctx.output, layout());
  w.write_scalar("/value", value);
  w.commit(ctx.provenance({{"made_up_error", 1e-3 * value, "1", "a stand-in error estimate"}}));
}

}  // namespace

int main(int argc, char** argv) {
  cli::ParamTable t;
  t.real("value", "1", 1.0, "number added to the inputs' values")
      .real("sleep_s", "s", 0.0, "wall time to sleep before writing", cli::non_negative())
      .flag("fail", false, "exit 2 instead of writing")
      .text("tag", "", "free text, only to make instances differ");
  const cli::StageSpec spec{"teststage",
                            "Stand-in stage for tests",
                            "Adds its value to its inputs' values.",
                            t,
                            {{"a", "tidepile.teststage", "first input", false},
                             {"b", "tidepile.teststage", "second input", false},
                             {"g", "tidepile.teststage", "gathered inputs", false, true}},
                            &layout(),
                            "teststage.h5",
                            {}};
  return cli::run_stage(argc, argv, spec, run);
}
