#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace tidepile {
/// The whole content of a text file; nullopt when it cannot be read (the caller says why it needed it).
std::optional<std::string> read_text_file(const std::filesystem::path& path);

/// Writes `bytes` to `path` whole or not at all: to `path`.tmp-PID, every write checked, flushed to
/// disk, then renamed. Otherwise an Error with exit code 2 (the disk, its space or its permissions
/// are the user's to mend) naming the path, the call that failed and why ("No space left on
/// device"), with the temporary removed.
void write_binary_file(const std::filesystem::path& path, std::string_view bytes);
inline void write_text_file(const std::filesystem::path& path, std::string_view text) { write_binary_file(path, text); }

/// Checks, before any work, that `path` can be written: makes its parent directories and creates
/// and removes `path`.tmp-PID there. Error with exit code 2 naming the path and why otherwise (a
/// read-only tree, a parent that is a file, no permission).
void probe_writable(const std::filesystem::path& path);

/// Removes the `path`.tmp-PID files a killed writer of `path` left behind (PID no longer alive);
/// those of a live process are kept. Every writer calls it before it starts.
void remove_stale_temporaries(const std::filesystem::path& path);
}  // namespace tidepile
