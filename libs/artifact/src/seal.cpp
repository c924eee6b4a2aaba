#include "seal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <string_view>

#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"

namespace tidepile::artifact::seal {

namespace {

constexpr std::string_view magic = "tidepile-seal sha256 ";
constexpr std::size_t hex_digits = 64;
// HDF5 file format specification, section II.A: the superblock's format signature.
constexpr std::string_view hdf5_signature = "\x89HDF\r\n\x1a\n";

std::string header_for(const std::string& hex) {
  std::string header = std::string(magic) + hex + "\n";
  header.resize(user_block_bytes, '\0');
  return header;
}

[[noreturn]] void damaged(const std::filesystem::path& path, const std::string& found,
                          const std::string& expected_kind) {
  throw InputError(InputProblem{path.string(), "", found,
                                fmt::format("a {} artifact (rebuild it, or restore it from a copy)", expected_kind)});
}

bool holds_at(std::string_view bytes, std::size_t offset, std::string_view expected) {
  return bytes.size() >= offset + expected.size() && bytes.substr(offset, expected.size()) == expected;
}

}  // namespace

std::string sealed(std::string_view image) {
  Sha256 hash;
  hash.update(image);
  std::string file = header_for(hash.hex());
  file.append(image);
  return file;
}

namespace {

/// The user block and the superblock's signature behind it, or less when the file is shorter.
std::string read_head(std::ifstream& in) {
  std::string head(user_block_bytes + hdf5_signature.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

std::string hash_after_user_block(std::ifstream& in) {
  in.clear();
  in.seekg(static_cast<std::streamoff>(user_block_bytes));
  return sha256_rest(in);
}

}  // namespace

void check_file(const std::filesystem::path& path, const std::string& expected_kind) {
  std::error_code ignored;
  std::ifstream in(path, std::ios::binary);
  if (!std::filesystem::is_regular_file(path, ignored) || !in) return;  // h5::why_unopenable says why
  const std::string head = read_head(in);
  if (holds_at(head, 0, hdf5_signature)) return;
  if (!holds_at(head, 0, magic)) {
    // An HDF5 superblock behind a user block that is not a seal: a seal hit by damage.
    if (holds_at(head, user_block_bytes, hdf5_signature))
      damaged(path, "a damaged file: its seal is unreadable", expected_kind);
    return;  // not HDF5 at all, which HDF5's open reports
  }
  if (!holds_at(head, user_block_bytes, hdf5_signature))
    damaged(path, "a damaged file: no HDF5 superblock behind its seal", expected_kind);
  const std::string actual = hash_after_user_block(in);
  if (head.substr(0, user_block_bytes) != header_for(actual))
    damaged(path,
            fmt::format("a damaged file: its bytes hash to sha256 {}…, its seal says {}…", actual.substr(0, 12),
                        head.substr(magic.size(), 12)),
            expected_kind);
}

}  // namespace tidepile::artifact::seal
