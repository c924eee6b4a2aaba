#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace tidepile {
/// The whole content of a text file; nullopt when it cannot be read (the caller says why it needed it).
std::optional<std::string> read_text_file(const std::filesystem::path& path);

/// Writes `text` to `path` whole or not at all: to `path`.tmp-PID, every write checked, flushed to
/// disk, then renamed. Error (naming the path, the call that failed and why: "No space left on
/// device") otherwise, with the temporary removed.
void write_text_file(const std::filesystem::path& path, std::string_view text);

/// Removes the `path`.tmp-PID files a killed writer of `path` left behind (PID no longer alive);
/// those of a live process are kept. Every writer calls it before it starts.
void remove_stale_temporaries(const std::filesystem::path& path);
}  // namespace tidepile
