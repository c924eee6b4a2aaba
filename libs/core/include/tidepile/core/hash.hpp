#pragma once
#include <cstddef>
#include <filesystem>
#include <istream>
#include <memory>
#include <string>
#include <string_view>

namespace tidepile {

/// Incremental SHA-256 (OpenSSL). SHA-256 rather than a faster non-cryptographic hash
/// because cache keys and input hashes must be collision-safe and checkable with `sha256sum`.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  Sha256& update(const void* data, std::size_t size);
  Sha256& update(std::string_view text) { return update(text.data(), text.size()); }
  /// Lower-case hex digest; the object cannot be updated afterwards.
  std::string hex();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::string sha256_hex(std::string_view text);
/// Hash of what is left of a stream, from where it stands to its end.
std::string sha256_rest(std::istream& in);
/// Hash of a file's bytes; throws InputError naming the file when it cannot be read.
std::string sha256_file(const std::filesystem::path& path);

}  // namespace tidepile
