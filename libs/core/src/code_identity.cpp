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

/// The executable's bytes with its one version block zeroed (all of them as they are when the
/// marker is absent or not unique: then the version text counts as code, which is only stricter).
std::string blank_version_block(std::string bytes) {
  const std::string_view marker = version_block_marker;
  const auto at = bytes.find(marker);
  if (at == std::string::npos || bytes.find(marker, at + 1) != std::string::npos) return bytes;
  bytes.replace(at, std::min(version_block_size, bytes.size() - at), std::string(version_block_size, '\0'), 0,
                std::min(version_block_size, bytes.size() - at));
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
