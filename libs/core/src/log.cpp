#include "tidepile/core/log.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "tidepile/core/error.hpp"

namespace tidepile {

void init_logging(const std::string& level) {
  const auto parsed = spdlog::level::from_str(level);
  if (parsed == spdlog::level::off && level != "off")
    throw InputError(InputProblem{"command line", "--log-level", level, "one of trace, debug, info, warn, error, off"});
  spdlog::drop("tidepile");
  auto logger = spdlog::stderr_color_mt("tidepile");
  logger->set_pattern("[%^%l%$] %v");
  logger->set_level(parsed);
  spdlog::set_default_logger(logger);
}

}  // namespace tidepile
