#pragma once
// Internal: the seal, a SHA-256 of an artifact's bytes kept in the HDF5 user block. libhdf5 1.10
// trusts its own metadata: a flipped bit in a global heap crashed it (H5HG_read, SIGSEGV) inside a
// reader, where no check of ours could run. The seal is checked before HDF5 sees the file, so a
// damaged artifact is an input error that names the file, never a crash. Format:
// docs/reliability.md, "The seal"; scripts/artifact_seal.py reads and writes the same bytes.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace tidepile::artifact::seal {

/// The user block's size: HDF5's smallest, so the superblock starts at this offset.
inline constexpr std::size_t user_block_bytes = 512;

/// The file's bytes for an HDF5 image made with a user block of user_block_bytes: the seal, then
/// the image (libhdf5 leaves the user block out of H5Fget_file_image).
std::string sealed(std::string_view image);

/// Throws InputError naming `path` unless the file bears an intact seal or is an unsealed HDF5
/// file (one made by another program, e.g. h5py), which is read as it is.
void check_file(const std::filesystem::path& path, const std::string& expected_kind);

}  // namespace tidepile::artifact::seal
