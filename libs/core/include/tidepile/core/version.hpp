#pragma once
#include <string_view>

namespace tidepile {
/// Producer version recorded in every artifact and cache key: project version + `git describe`.
std::string_view version();
}  // namespace tidepile
