#pragma once
// The runner's live progress (issue 30): where a run stands, from workflow::RunSnapshot, shown
// in place on a terminal (one status line under the log, redrawn below every log line) and as a
// plain "progress:" log line every `log_interval_s` otherwise (a log file, a batch job).
#include <functional>

#include "tidepile/workflow/run_progress.hpp"

namespace tidepile {

/// Installs the display (on a terminal: a logger whose sink keeps the status line below the log)
/// and returns the runner's on_progress callback. `log_interval_s`: between plain lines.
std::function<void(const workflow::RunSnapshot&)> live_progress(double log_interval_s);

/// Clears the status line (at the end of a run, before the summary).
void end_live_progress();

}  // namespace tidepile
