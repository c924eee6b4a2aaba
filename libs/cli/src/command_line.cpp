#include "tidepile/cli/command_line.hpp"

#include <spdlog/spdlog.h>

#include <iostream>
#include <new>

#include "tidepile/core/error.hpp"

namespace tidepile::cli {

std::optional<int> parse_or_exit(CLI::App& app, int argc, char** argv, const std::string& program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << program << ": " << e.what() << " (see --help)\n";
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
