#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace tidepile {
/// The whole content of a text file; nullopt when it cannot be read (the caller says why it needed it).
std::optional<std::string> read_text_file(const std::filesystem::path& path);
}  // namespace tidepile
