#pragma once
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/provenance.hpp"

namespace tidepile::artifact {

/// Opens an artifact and checks it against its layout before anything is read: schema name,
/// schema version, and every required dataset's presence, dtype and shape. Every mismatch is
/// an InputError naming the file, the path inside it, what was expected and what was found.
class Reader {
 public:
  Reader(std::filesystem::path path, const Layout& layout);
  /// Opens any tidepile artifact without a layout check (provenance, attributes, generic tools).
  explicit Reader(std::filesystem::path path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  template <class T>
  using RowMatrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// A 2-D dataset (also any N×3 array); T must be the stored dtype.
  template <class T = double>
  [[nodiscard]] RowMatrix<T> matrix(const std::string& path) const;
  /// A 1-D dataset.
  template <class T = double>
  [[nodiscard]] Eigen::Matrix<T, Eigen::Dynamic, 1> vector(const std::string& path) const;
  [[nodiscard]] double scalar(const std::string& path) const;
  [[nodiscard]] std::string string(const std::string& path) const;
  [[nodiscard]] std::vector<std::string> strings(const std::string& path) const;  ///< 1-D string dataset
  [[nodiscard]] double attribute_double(const std::string& object_path, const std::string& name) const;
  [[nodiscard]] std::string attribute_string(const std::string& object_path, const std::string& name) const;

  /// Reads every float dataset of the layout and checks it is finite (or NaN where the layout says
  /// NaN means "not known"): for a reader that passes the file on whole (the report's script).
  void check_values() const;

  [[nodiscard]] bool has(const std::string& path) const;
  /// Names of the members of a group, in name order (e.g. the snapshots).
  [[nodiscard]] std::vector<std::string> members(const std::string& group_path) const;
  /// Every scalar float64 dataset below a group, depth first in name order, as (path relative
  /// to the group, value): what the runner's campaign table collects from /summary.
  [[nodiscard]] std::vector<std::pair<std::string, double>> scalars_below(const std::string& group_path) const;
  [[nodiscard]] Provenance provenance() const;
  [[nodiscard]] const std::filesystem::path& path() const;

 private:
  void open(const std::string& expected_kind);
  void read_raw(const std::string& path, DType type, std::size_t rank, std::vector<long long>& dims,
                std::vector<unsigned char>& bytes) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Hash of what an artifact holds (names, dtypes, shapes, values, attributes, in name order),
/// leaving out volatile_attributes(): equal results hash equal whatever the thread count or
/// wall time, and independently of how HDF5 laid out the bytes.
std::string content_hash(const std::filesystem::path& path);

}  // namespace tidepile::artifact
