#pragma once
#include <optional>

namespace tidepile {

/// Seconds the processors this process may run on (its affinity mask) have spent idle since boot,
/// from /proc/stat (idle + iowait, and niced work, which gives way to ours); nullopt where that
/// cannot be read. Its change over a stretch
/// of wall time is how many of those processors stood free meanwhile: what the thread governor
/// asks before it lets a team of threads compete for them (issue 30).
std::optional<double> idle_cpu_seconds();

/// The machine's physical memory in bytes (nullopt where it cannot be told): the bound a size
/// check compares a run's estimate with before any work starts.
std::optional<double> physical_memory_bytes();

}  // namespace tidepile
