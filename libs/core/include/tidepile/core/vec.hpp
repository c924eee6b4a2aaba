#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace tidepile {
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
/// N×3 row-major matrix: one row per particle or sample, the layout of every artifact.
using MatN3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatN3f = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatN3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using VecX = Eigen::VectorXd;
using VecXi = Eigen::VectorXi;

/// Rows of an N×3 matrix from a vector of 3-vectors (particle arrays to artifact layout).
inline MatN3 to_rows(const std::vector<Vec3>& vectors) {
  MatN3 rows(static_cast<Eigen::Index>(vectors.size()), 3);
  for (std::size_t i = 0; i < vectors.size(); ++i) rows.row(static_cast<Eigen::Index>(i)) = vectors[i];
  return rows;
}

/// Stable ids as an Eigen column (for artifacts) and back.
using IdVector = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>;
inline IdVector to_id_vector(const std::vector<std::int64_t>& ids) {
  return Eigen::Map<const IdVector>(ids.data(), static_cast<Eigen::Index>(ids.size()));
}
inline std::vector<std::int64_t> from_id_vector(const IdVector& ids) { return {ids.data(), ids.data() + ids.size()}; }
}  // namespace tidepile
