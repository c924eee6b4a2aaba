#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "tidepile/artifact/layout.hpp"

namespace tidepile::artifact {

/// A per-particle field of a snapshot: a dataset of N scalars or N×3 vectors.
struct XdmfField {
  std::string name;
  std::string h5_path;
  int components = 1;  ///< 1 (scalar) or 3 (vector)
  DType dtype = DType::f64;
};

/// One snapshot of the particles: positions and the fields drawn on them.
struct XdmfFrame {
  double time_s = 0;
  std::string position_path;  ///< N×3 float64 dataset
  std::vector<XdmfField> fields;
};

/// Writes the XDMF 3 sidecar that lets ParaView open particle snapshots of an artifact as a
/// temporal collection of point clouds. The HDF5 file is referenced by its file name, so the
/// sidecar must sit next to it. Written to a temporary name and renamed, like artifacts.
void write_xdmf(const std::filesystem::path& xdmf_path, const std::filesystem::path& h5_path, long long particles,
                const std::vector<XdmfFrame>& frames);

}  // namespace tidepile::artifact
