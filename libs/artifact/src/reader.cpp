#include "tidepile/artifact/reader.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <map>

#include "h5.hpp"
#include "seal.hpp"
#include "tidepile/core/error.hpp"

namespace tidepile::artifact {

namespace {

[[noreturn]] void mismatch(const std::filesystem::path& file, const std::string& where, const std::string& found,
                           const std::string& expected) {
  throw InputError(InputProblem{file.string(), where, found, expected});
}

std::vector<long long> dims_of(hid_t dataset) {
  const h5::Handle space(H5Dget_space(dataset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return {dims.begin(), dims.end()};
}

std::string read_vlen_string(hid_t object, bool is_attribute) {
  const h5::Handle type = h5::string_type();
  char* text = nullptr;
  const herr_t rc = is_attribute ? H5Aread(object, type.get(), &text)
                                 : H5Dread(object, type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text);
  if (rc < 0 || text == nullptr) return {};
  std::string out(text);
  H5free_memory(text);
  return out;
}

}  // namespace

struct Reader::Impl {
  std::filesystem::path path;
  const Layout* layout;
  h5::Handle file;

  [[nodiscard]] h5::Handle open_dataset(const std::string& where, DType type, std::size_t rank) const {
    if (H5Lexists(file.get(), where.c_str(), H5P_DEFAULT) <= 0 ||
        H5Oexists_by_name(file.get(), where.c_str(), H5P_DEFAULT) <= 0)
      mismatch(path, where, "nothing", fmt::format("a {} dataset", to_string(type)));
    h5::Handle dset(H5Dopen2(file.get(), where.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dset.valid()) mismatch(path, where, "a group", "a dataset");
    const h5::Handle stored(H5Dget_type(dset.get()), H5Tclose);
    DType found{};
    if (!h5::dtype_of(stored.get(), found) || found != type)
      mismatch(path, where, h5::dtype_of(stored.get(), found) ? to_string(found) : "an unsupported type",
               to_string(type));
    const auto dims = dims_of(dset.get());
    if (dims.size() != rank) mismatch(path, where, "shape " + shape_text(dims), fmt::format("rank {}", rank));
    return dset;
  }

  void check_schema() const {
    if (H5Aexists(file.get(), "schema") <= 0) mismatch(path, "/ attribute 'schema'", "none", layout->schema);
    const h5::Handle attr(H5Aopen(file.get(), "schema", H5P_DEFAULT), H5Aclose);
    const std::string schema = read_vlen_string(attr.get(), true);
    if (schema != layout->schema)
      mismatch(path, "/ attribute 'schema'", "'" + schema + "'", "'" + layout->schema + "'");
    long long version = -1;
    if (H5Aexists(file.get(), "schema_version") > 0) {
      const h5::Handle vattr(H5Aopen(file.get(), "schema_version", H5P_DEFAULT), H5Aclose);
      H5Aread(vattr.get(), H5T_NATIVE_LLONG, &version);
    }
    if (version != layout->version)
      mismatch(path, "/ attribute 'schema_version'", std::to_string(version),
               fmt::format("version {} of {}", layout->version, layout->schema));
  }

  [[nodiscard]] std::vector<std::string> members(const std::string& group) const {
    std::vector<std::string> names;
    auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
      static_cast<std::vector<std::string>*>(data)->emplace_back(name);
      return 0;
    };
    H5Literate_by_name(file.get(), group.c_str(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names, H5P_DEFAULT);
    return names;
  }

  /// Concrete paths matching a layout pattern, expanding each "*" over the group members present.
  [[nodiscard]] std::vector<std::string> expand(const std::string& pattern) const {
    std::vector<std::string> prefixes{""};
    std::size_t start = 1;
    while (start <= pattern.size()) {
      const std::size_t end = std::min(pattern.find('/', start), pattern.size());
      const std::string segment = pattern.substr(start, end - start);
      std::vector<std::string> next;
      for (const auto& prefix : prefixes) {
        if (segment != "*") {
          next.push_back(prefix + "/" + segment);
          continue;
        }
        if (H5Lexists(file.get(), prefix.empty() ? "/" : prefix.c_str(), H5P_DEFAULT) <= 0) continue;
        for (const auto& name : members(prefix.empty() ? "/" : prefix)) next.push_back(prefix + "/" + name);
      }
      prefixes = std::move(next);
      start = end + 1;
    }
    return prefixes;
  }

  /// The first extent each rows name was first seen with, and where.
  using RowsSeen = std::map<std::string, std::pair<long long, std::string>>;

  void check_dataset(const DatasetSpec& spec, const std::string& where, RowsSeen& rows) const {
    if (spec.dtype == DType::str) {
      (void)open_dataset(where, DType::str, spec.shape.size());
      return;
    }
    const h5::Handle dset = open_dataset(where, spec.dtype, spec.shape.size());
    const auto dims = dims_of(dset.get());
    for (std::size_t i = 0; i < dims.size(); ++i)
      if (spec.shape[i] >= 0 && spec.shape[i] != dims[i])
        mismatch(path, where, "shape " + shape_text(dims), "shape " + shape_text(spec.shape));
    if (spec.rows.empty()) return;
    const auto [seen, first] = rows.try_emplace(spec.rows, dims[0], where);
    if (!first && seen->second.first != dims[0])
      mismatch(
          path, where, fmt::format("{} rows", dims[0]),
          fmt::format("the {} rows of {} (both are '{}' rows)", seen->second.first, seen->second.second, spec.rows));
  }

  void check_layout() const {
    RowsSeen rows;
    for (const auto& spec : layout->datasets) {
      const bool wildcard = spec.path.find('*') != std::string::npos;
      for (const auto& where : expand(spec.path)) {
        const bool present = H5Lexists(file.get(), where.c_str(), H5P_DEFAULT) > 0;
        if (!present && (wildcard || !spec.required)) continue;
        check_dataset(spec, where, rows);
      }
    }
  }

  /// A float dataset must be finite unless its layout says NaN means "not known".
  template <class T>
  void check_finite(const std::string& where, const std::vector<unsigned char>& bytes) const {
    const DatasetSpec* spec = layout == nullptr ? nullptr : layout->find(where);
    if (spec == nullptr) return;
    const std::size_t n = bytes.size() / sizeof(T);
    for (std::size_t i = 0; i < n; ++i) {
      T value;
      std::memcpy(&value, bytes.data() + i * sizeof(T), sizeof(T));
      if (std::isfinite(value) || (spec->nan_means_unknown && std::isnan(value))) continue;
      mismatch(path, where, fmt::format("{} at element {}", value, i),
               spec->nan_means_unknown ? "a finite value or NaN (not known)" : "finite values");
    }
  }
};

Reader::Reader(std::filesystem::path path, const Layout& layout)
    : impl_(std::make_unique<Impl>(Impl{std::move(path), &layout, {}})) {
  open(layout.schema);
  impl_->check_schema();
  impl_->check_layout();
}

Reader::Reader(std::filesystem::path path) : impl_(std::make_unique<Impl>(Impl{std::move(path), nullptr, {}})) {
  open("tidepile");
}

void Reader::open(const std::string& expected_kind) {
  h5::silence_errors();
  if (!std::filesystem::exists(impl_->path))
    mismatch(impl_->path, "", "no such file", fmt::format("a {} artifact", expected_kind));
  seal::check_file(impl_->path, expected_kind);
  impl_->file = h5::Handle(H5Fopen(impl_->path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!impl_->file.valid())
    mismatch(impl_->path, "", h5::why_unopenable(impl_->path), fmt::format("a {} artifact", expected_kind));
}

Reader::~Reader() = default;

void Reader::check_values() const {
  if (impl_->layout == nullptr) return;
  std::vector<long long> dims;
  std::vector<unsigned char> bytes;
  for (const auto& spec : impl_->layout->datasets) {
    if (spec.dtype != DType::f64 && spec.dtype != DType::f32) continue;
    for (const auto& where : impl_->expand(spec.path))
      if (has(where)) read_raw(where, spec.dtype, spec.shape.size(), dims, bytes);
  }
}

const std::filesystem::path& Reader::path() const { return impl_->path; }

bool Reader::has(const std::string& where) const {
  return H5Lexists(impl_->file.get(), where.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::string> Reader::members(const std::string& group_path) const {
  if (!has(group_path)) mismatch(impl_->path, group_path, "nothing", "a group");
  return impl_->members(group_path);
}

void Reader::read_raw(const std::string& where, DType type, std::size_t rank, std::vector<long long>& dims,
                      std::vector<unsigned char>& bytes) const {
  const h5::Handle dset = impl_->open_dataset(where, type, rank);
  dims = dims_of(dset.get());
  std::size_t count = 1;
  for (const auto d : dims) count *= static_cast<std::size_t>(d);
  bytes.resize(count * element_bytes(type));
  if (count > 0 && H5Dread(dset.get(), h5::memory_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0)
    mismatch(impl_->path, where, "unreadable data", "a readable dataset");
  if (type == DType::f64) impl_->check_finite<double>(where, bytes);
  if (type == DType::f32) impl_->check_finite<float>(where, bytes);
}

template <class T>
Reader::RowMatrix<T> Reader::matrix(const std::string& where) const {
  std::vector<long long> dims;
  std::vector<unsigned char> bytes;
  read_raw(where, detail::dtype_of_scalar<T>(), 2, dims, bytes);
  RowMatrix<T> out(dims[0], dims[1]);
  if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

template <class T>
Eigen::Matrix<T, Eigen::Dynamic, 1> Reader::vector(const std::string& where) const {
  std::vector<long long> dims;
  std::vector<unsigned char> bytes;
  read_raw(where, detail::dtype_of_scalar<T>(), 1, dims, bytes);
  Eigen::Matrix<T, Eigen::Dynamic, 1> out(dims[0]);
  if (!bytes.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

double Reader::scalar(const std::string& where) const {
  std::vector<long long> dims;
  std::vector<unsigned char> bytes;
  read_raw(where, DType::f64, 0, dims, bytes);
  double value = 0;
  std::memcpy(&value, bytes.data(), sizeof value);
  return value;
}

std::string Reader::string(const std::string& where) const {
  const h5::Handle dset = impl_->open_dataset(where, DType::str, 0);
  return read_vlen_string(dset.get(), false);
}

std::vector<std::string> Reader::strings(const std::string& where) const {
  const h5::Handle dset = impl_->open_dataset(where, DType::str, 1);
  const auto dims = dims_of(dset.get());
  std::vector<char*> raw(static_cast<std::size_t>(dims[0]), nullptr);
  const h5::Handle type = h5::string_type();
  if (!raw.empty() && H5Dread(dset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0)
    mismatch(impl_->path, where, "unreadable strings", "a string dataset");
  std::vector<std::string> out;
  for (char* text : raw) {
    out.emplace_back(text ? text : "");
    H5free_memory(text);
  }
  return out;
}

double Reader::attribute_double(const std::string& object_path, const std::string& name) const {
  if (H5Aexists_by_name(impl_->file.get(), object_path.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
    mismatch(impl_->path, object_path + " attribute '" + name + "'", "nothing", "a number");
  const h5::Handle attr(H5Aopen_by_name(impl_->file.get(), object_path.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose);
  double value = 0;
  H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value);
  return value;
}

std::string Reader::attribute_string(const std::string& object_path, const std::string& name) const {
  if (H5Aexists_by_name(impl_->file.get(), object_path.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
    mismatch(impl_->path, object_path + " attribute '" + name + "'", "nothing", "a string");
  const h5::Handle attr(H5Aopen_by_name(impl_->file.get(), object_path.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose);
  return read_vlen_string(attr.get(), true);
}

std::vector<std::pair<std::string, double>> Reader::scalars_below(const std::string& group_path) const {
  std::vector<std::pair<std::string, double>> out;
  if (!has(group_path)) return out;
  for (const auto& name : members(group_path)) {
    const std::string where = group_path + "/" + name;
    H5O_info_t info;
    if (H5Oget_info_by_name(impl_->file.get(), where.c_str(), &info, H5P_DEFAULT) < 0) continue;
    if (info.type == H5O_TYPE_GROUP) {
      for (auto& [sub, value] : scalars_below(where)) out.emplace_back(name + "/" + sub, value);
      continue;
    }
    const h5::Handle dset(H5Dopen2(impl_->file.get(), where.c_str(), H5P_DEFAULT), H5Dclose);
    const h5::Handle type(H5Dget_type(dset.get()), H5Tclose);
    DType found{};
    if (!h5::dtype_of(type.get(), found) || found != DType::f64 || !dims_of(dset.get()).empty()) continue;
    out.emplace_back(name, scalar(where));
  }
  return out;
}

Provenance Reader::provenance() const {
  Provenance p;
  p.producer = attribute_string("/", "producer");
  p.producer_version = attribute_string("/", "producer_version");
  p.parameters_yaml = attribute_string("/", "parameters_yaml");
  const YAML::Node inputs = YAML::Load(attribute_string("/", "input_hashes_yaml"));
  for (const auto& entry : inputs) p.input_hashes[entry.first.as<std::string>()] = entry.second.as<std::string>();
  p.wall_time_s = attribute_double("/", "wall_time_s");
  p.threads = static_cast<int>(attribute_double("/", "threads"));
  if (has("/error_estimates")) {
    for (const auto& name : members("/error_estimates")) {
      const std::string where = "/error_estimates/" + name;
      p.error_estimates.push_back(
          {name, scalar(where), attribute_string(where, "unit"), attribute_string(where, "description")});
    }
  }
  return p;
}

template Reader::RowMatrix<double> Reader::matrix<double>(const std::string&) const;
template Reader::RowMatrix<float> Reader::matrix<float>(const std::string&) const;
template Reader::RowMatrix<std::int32_t> Reader::matrix<std::int32_t>(const std::string&) const;
template Reader::RowMatrix<std::int64_t> Reader::matrix<std::int64_t>(const std::string&) const;
template Reader::RowMatrix<std::uint8_t> Reader::matrix<std::uint8_t>(const std::string&) const;
template Eigen::VectorXd Reader::vector<double>(const std::string&) const;
template Eigen::VectorXf Reader::vector<float>(const std::string&) const;
template Eigen::Matrix<std::int32_t, -1, 1> Reader::vector<std::int32_t>(const std::string&) const;
template Eigen::Matrix<std::int64_t, -1, 1> Reader::vector<std::int64_t>(const std::string&) const;
template Eigen::Matrix<std::uint8_t, -1, 1> Reader::vector<std::uint8_t>(const std::string&) const;

}  // namespace tidepile::artifact
