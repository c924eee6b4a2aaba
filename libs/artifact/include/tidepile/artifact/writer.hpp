#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/provenance.hpp"

namespace tidepile::artifact {

/// Writes one artifact atomically: everything goes to "<final>.tmp-<pid>", which is renamed to
/// the final path by commit(). A writer destroyed without commit (an exception, a failed check)
/// removes its temporary file, so the final path only ever holds complete artifacts.
/// Bytes are deterministic: no object timestamps, attributes in a fixed order.
class Writer {
 public:
  Writer(std::filesystem::path final_path, const Layout& layout);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Any dense Eigen expression of double, float, int32, int64 or uint8; a column vector is
  /// stored 1-D, a matrix as rows × cols in row-major order. Dtype and shape must match the layout.
  template <class Derived>
  void write(const std::string& path, const Eigen::DenseBase<Derived>& data);
  void write(const std::string& path, const std::vector<double>& values);
  void write_scalar(const std::string& path, double value);
  void write_string(const std::string& path, const std::string& text);
  /// A 1-D dataset of variable-length UTF-8 strings (layout shape {-1}).
  void write_strings(const std::string& path, const std::vector<std::string>& texts);
  /// Attribute on an already-written dataset or group (e.g. a snapshot's time).
  void write_attribute(const std::string& object_path, const std::string& name, double value);
  void write_attribute(const std::string& object_path, const std::string& name, const std::string& value);

  /// Checks every required dataset is present, writes the provenance, closes and renames.
  void commit(const Provenance& provenance);

  [[nodiscard]] const std::filesystem::path& final_path() const;

 private:
  void write_raw(const std::string& path, DType type, const std::vector<long long>& dims, const void* data);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

template <class Derived>
void Writer::write(const std::string& path, const Eigen::DenseBase<Derived>& data) {
  using Scalar = typename Derived::Scalar;
  const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = data;
  std::vector<long long> dims{static_cast<long long>(row_major.rows())};
  if (Derived::ColsAtCompileTime != 1) dims.push_back(static_cast<long long>(row_major.cols()));
  write_raw(path, detail::dtype_of_scalar<Scalar>(), dims, row_major.data());
}

}  // namespace tidepile::artifact
