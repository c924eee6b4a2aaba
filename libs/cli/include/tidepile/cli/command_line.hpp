#pragma once
// What every tidepile executable does around its own work: parse with CLI11 (help exits 0, a
// parse error exits 2 with a pointer to --help), and map exceptions to the exit codes.
#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>

namespace tidepile::cli {

/// nullopt when the command line parsed; otherwise the exit code (after printing help or the error).
std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv, const std::string& program);

/// Runs `body`; tidepile::Error → its code (the message logged), other exceptions → 1.
int run_guarded(const std::function<int()>& body);

}  // namespace tidepile::cli
