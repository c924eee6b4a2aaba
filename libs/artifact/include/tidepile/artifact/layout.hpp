#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace tidepile::artifact {

enum class DType { f64, f32, i32, i64, u8, str };
std::string to_string(DType type);
/// Bytes of one element (0 for strings, which are variable-length).
std::size_t element_bytes(DType type);

/// One dataset of an artifact: where it lives, what it holds, in which unit.
/// A path segment "*" matches any one group name (e.g. "/snapshots/*/position").
struct DatasetSpec {
  std::string path;
  DType dtype = DType::f64;
  std::vector<long long> shape;  ///< empty: scalar; -1: any extent along that axis
  std::string unit;              ///< SI unit text ("m", "m/s^2", "1" for dimensionless)
  std::string doc;
  bool required = true;
  bool compressed = false;  ///< chunked + shuffle + deflate (long time series, snapshots)
  /// Datasets with the same name here have the same first extent (one row per grain, per sample):
  /// the reader checks that they agree, so no reader indexes one array by another's length.
  std::string rows{};
  /// NaN stands for "not known" (a summary value that needs a reference run); every other float
  /// dataset must be finite, and the reader refuses one that is not, naming the file and dataset.
  bool nan_means_unknown = false;
};

/// The layout of one artifact kind: the single description its writer, its reader,
/// the schema file in schemas/ and the tests all use.
struct Layout {
  std::string schema;  ///< e.g. "tidepile.sandpile"
  int version = 1;
  std::string doc;
  std::vector<DatasetSpec> datasets;

  /// The spec whose path (with wildcards) matches `path`, if any.
  [[nodiscard]] const DatasetSpec* find(const std::string& path) const;
};

/// `layout` with `rows` set on every dataset whose path starts with a prefix given (a group
/// "/grains/", or a dataset "/time"; "*" as in paths) and whose first axis is free.
Layout with_rows(Layout layout, const std::vector<std::pair<std::string, std::string>>& prefix_and_rows);

/// True when `path` matches `pattern` segment by segment ("*" matches one segment).
bool path_matches(const std::string& pattern, const std::string& path);

/// Shape as text, e.g. "(N, 3)" or "scalar".
std::string shape_text(const std::vector<long long>& shape);

/// JSON description of the layout (schemas/artifacts/<schema>.json).
std::string layout_to_json(const Layout& layout);

namespace detail {
template <class T>
constexpr DType dtype_of_scalar() {
  if constexpr (std::is_same_v<T, double>)
    return DType::f64;
  else if constexpr (std::is_same_v<T, float>)
    return DType::f32;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return DType::i32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return DType::i64;
  else {
    static_assert(std::is_same_v<T, std::uint8_t>, "artifact datasets hold f64, f32, i32, i64 or u8");
    return DType::u8;
  }
}
}  // namespace detail

}  // namespace tidepile::artifact
