#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace tidepile {

/// Producer version recorded in every artifact: project version + `git describe`. A label for
/// people: what a cache key relies on is code_identity().
std::string_view version();

/// The block of the executable that holds the version text: the marker, then the text, NUL-padded.
inline constexpr std::size_t version_block_size = 96;
inline constexpr const char* version_block_marker = "TIDEPILE-VERSION:";

/// What the running executable computes, as "sha256:<hex>": its own bytes with the version block
/// blanked, then the bytes of each of `extra_files` (files the stage's results depend on that are
/// not compiled in, e.g. the report's script). Two builds from the same sources and flags have the
/// same identity whatever the commit or its "-dirty" mark; any change to the code the executable
/// links, or to those files, changes it.
std::string code_identity(const std::vector<std::filesystem::path>& extra_files = {});

/// The same for an executable file, given its bytes (the version block found by its marker).
std::string code_identity_of_bytes(std::string bytes);

}  // namespace tidepile
