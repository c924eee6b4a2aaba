#include <algorithm>
#include <fstream>
#include <iterator>

#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/version.hpp"

namespace tidepile {

namespace {

std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ExitCode::internal, "code identity: cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The executable's bytes with its one version block zeroed: the marker followed by text (the
/// marker's own literal, used to read the block, is followed by its NUL). All bytes as they are
/// when there is no such block or more than one: the version text then counts as code, which is
/// only stricter.
std::string blank_version_block(std::string bytes) {
  const std::string_view marker = version_block_marker;
  std::size_t block = std::string::npos;
  for (auto at = bytes.find(marker); at != std::string::npos; at = bytes.find(marker, at + 1)) {
    if (at + marker.size() >= bytes.size() || bytes[at + marker.size()] == '\0') continue;
    if (block != std::string::npos) return bytes;
    block = at;
  }
  if (block == std::string::npos) return bytes;
  const std::size_t size = std::min(version_block_size, bytes.size() - block);
  std::fill_n(bytes.begin() + static_cast<std::ptrdiff_t>(block), size, '\0');
  return bytes;
}

}  // namespace

std::string code_identity_of_bytes(std::string bytes) {
  return "sha256:" + sha256_hex(blank_version_block(std::move(bytes)));
}

std::string code_identity(const std::vector<std::filesystem::path>& extra_files) {
  if (extra_files.empty()) return code_identity_of_bytes(read_bytes("/proc/self/exe"));
  Sha256 h;
  h.update(code_identity_of_bytes(read_bytes("/proc/self/exe")));
  for (const auto& file : extra_files) {
    h.update("\nfile " + file.filename().string() + "\n");
    h.update(read_bytes(file));
  }
  return "sha256:" + h.hex();
}

}  // namespace tidepile
