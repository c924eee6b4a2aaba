#pragma once
#include <string>

namespace tidepile {
/// Sets up the process logger (stderr, "[level] message"); level is one of
/// trace, debug, info, warn, error, off. Throws InputError for another name.
void init_logging(const std::string& level);
}  // namespace tidepile
