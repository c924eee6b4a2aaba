#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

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
}  // namespace tidepile
