#include "tidepile/cli/command_line.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <iostream>
#include <new>

#include "tidepile/core/closest.hpp"
#include "tidepile/core/error.hpp"

namespace tidepile::cli {

namespace {

/// For a first word that is none of the app's subcommands: the one it is near, or for "dry-run"
/// (a word people try) the option that does it.
std::string subcommand_hint(CLI::App& app, int argc, char** argv) {
  const auto subcommands = app.get_subcommands([](CLI::App*) { return true; });
  if (subcommands.empty() || argc < 2 || argv[1][0] == '-') return "";
  const std::string word = argv[1];
  std::vector<std::string> names;
  for (const auto* sub : subcommands) names.push_back(sub->get_name());
  if (std::find(names.begin(), names.end(), word) != names.end()) return "";
  if (word == "dry-run" || word == "dryrun" || word == "plan") return "; a dry run is `" + app.get_name() + " run -n`";
  const auto near = closest_name(word, names);
  return near ? "; did you mean `" + app.get_name() + " " + *near + "`?" : "";
}

}  // namespace

std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv, const std::string& program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << program << ": " << e.what() << subcommand_hint(app, argc, argv) << " (see --help)\n";
    return static_cast<int>(ExitCode::bad_input);
  }
  return std::nullopt;
}

int run_guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    spdlog::error("{}", e.what());
    return static_cast<int>(e.code());
  } catch (const std::bad_alloc&) {
    // Only the parameters can ask for more memory than there is (a scene of 1e12 grains, a window
    // of 1e15 s of samples): a bad input, told as such.
    spdlog::error(
        "out of memory: the parameters ask for more than this machine has (the grain count, or a hold "
        "or window that needs that many samples or snapshots); reduce them");
    return static_cast<int>(ExitCode::bad_input);
  } catch (const std::exception& e) {
    spdlog::error("internal error: {}", e.what());
    return static_cast<int>(ExitCode::internal);
  }
}

}  // namespace tidepile::cli
