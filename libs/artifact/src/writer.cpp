#include "tidepile/artifact/writer.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <system_error>

#include "h5.hpp"
#include "seal.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/text_file.hpp"
#include "tidepile/core/version.hpp"

namespace tidepile::artifact {

namespace {

/// Object-creation list with timestamps off: timestamps are what makes equal content differ in bytes.
h5::Handle untimed(hid_t plist_class) {
  h5::Handle plist(H5Pcreate(plist_class), H5Pclose);
  H5Pset_obj_track_times(plist.get(), false);
  return plist;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw Error(ExitCode::internal, "HDF5: " + what);
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string part;
  for (const char c : path) {
    if (c == '/') {
      if (!part.empty()) parts.push_back(part);
      part.clear();
    } else {
      part.push_back(c);
    }
  }
  if (!part.empty()) parts.push_back(part);
  return parts;
}

void write_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  const h5::Handle type = h5::string_type();
  const h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const h5::Handle attr(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  require(attr.valid(), "cannot create attribute " + name);
  const char* text = value.c_str();
  require(H5Awrite(attr.get(), type.get(), &text) >= 0, "cannot write attribute " + name);
}

void write_double_attribute(hid_t object, const std::string& name, double value) {
  const h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const h5::Handle attr(H5Acreate2(object, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose);
  require(attr.valid(), "cannot create attribute " + name);
  require(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value) >= 0, "cannot write attribute " + name);
}

void write_int_attribute(hid_t object, const std::string& name, long long value) {
  const h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const h5::Handle attr(H5Acreate2(object, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose);
  require(attr.valid(), "cannot create attribute " + name);
  require(H5Awrite(attr.get(), H5T_NATIVE_LLONG, &value) >= 0, "cannot write attribute " + name);
}

std::string input_hashes_yaml(const std::map<std::string, std::string>& hashes) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& [name, hash] : hashes) out << YAML::Key << name << YAML::Value << hash;
  out << YAML::EndMap;
  return out.c_str();
}

bool shape_fits(const std::vector<long long>& expected, const std::vector<long long>& found) {
  if (expected.size() != found.size()) return false;
  for (std::size_t i = 0; i < expected.size(); ++i)
    if (expected[i] >= 0 && expected[i] != found[i]) return false;
  return true;
}

}  // namespace

struct Writer::Impl {
  std::filesystem::path final_path;
  const Layout& layout;
  h5::Handle file;
  std::vector<std::string> written;

  Impl(std::filesystem::path final, const Layout& lay) : final_path(std::move(final)), layout(lay) {}

  void ensure_parent_groups(const std::string& path) {
    const auto parts = split_path(path);
    std::string so_far;
    const h5::Handle gcpl = untimed(H5P_GROUP_CREATE);
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      so_far += "/" + parts[i];
      if (H5Lexists(file.get(), so_far.c_str(), H5P_DEFAULT) <= 0) {
        const h5::Handle created(H5Gcreate2(file.get(), so_far.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                                 H5Gclose);
        require(created.valid(), "cannot create group " + so_far);
      }
    }
  }

  const DatasetSpec& spec_for(const std::string& path, DType type, const std::vector<long long>& dims) const {
    const DatasetSpec* spec = layout.find(path);
    if (spec == nullptr)
      throw Error(ExitCode::internal,
                  fmt::format("{}: dataset {} is not in the layout of {}", final_path.string(), path, layout.schema));
    if (spec->dtype != type || !shape_fits(spec->shape, dims))
      throw Error(ExitCode::internal, fmt::format("{}: dataset {} written as {} {}, layout of {} says {} {}",
                                                  final_path.string(), path, to_string(type), shape_text(dims),
                                                  layout.schema, to_string(spec->dtype), shape_text(spec->shape)));
    return *spec;
  }

  h5::Handle create_dataset(const std::string& path, const DatasetSpec& spec, hid_t type, hid_t space,
                            const std::vector<hsize_t>& dims) {
    ensure_parent_groups(path);
    h5::Handle dcpl = untimed(H5P_DATASET_CREATE);
    if (spec.compressed && !dims.empty() && dims[0] > 0) {
      std::vector<hsize_t> chunk = dims;
      // ~64 KiB chunks along the first axis: big enough for deflate, small enough for partial reads.
      const hsize_t row_bytes = H5Tget_size(type) * (dims.size() > 1 ? dims[1] : 1);
      chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 65536 / std::max<hsize_t>(row_bytes, 1)));
      H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
      H5Pset_shuffle(dcpl.get());
      H5Pset_deflate(dcpl.get(), 4);
    }
    h5::Handle dset(H5Dcreate2(file.get(), path.c_str(), type, space, H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
    require(dset.valid(), "cannot create dataset " + path);
    written.push_back(path);
    return dset;
  }

  h5::Handle open_object(const std::string& path) const {
    h5::Handle object(H5Oopen(file.get(), path.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.valid()) throw Error(ExitCode::internal, "attribute on missing object " + path);
    return object;
  }

  void check_complete() const {
    for (const auto& spec : layout.datasets) {
      if (!spec.required || spec.path.find('*') != std::string::npos) continue;
      if (std::find(written.begin(), written.end(), spec.path) == written.end())
        throw Error(ExitCode::internal, fmt::format("{}: required dataset {} of {} was not written",
                                                    final_path.string(), spec.path, layout.schema));
    }
  }

  void write_provenance(const Provenance& p) {
    const hid_t root = file.get();
    write_string_attribute(root, "schema", layout.schema);
    write_int_attribute(root, "schema_version", layout.version);
    write_string_attribute(root, "producer", p.producer);
    write_string_attribute(root, "producer_version",
                           p.producer_version.empty() ? std::string(version()) : p.producer_version);
    write_string_attribute(root, "parameters_yaml", p.parameters_yaml);
    write_string_attribute(root, "input_hashes_yaml", input_hashes_yaml(p.input_hashes));
    write_double_attribute(root, "wall_time_s", p.wall_time_s);
    write_int_attribute(root, "threads", p.threads);
    write_error_estimates(p.error_estimates);
  }

  void write_error_estimates(const std::vector<ErrorEstimate>& estimates) {
    const h5::Handle gcpl = untimed(H5P_GROUP_CREATE);
    const h5::Handle group(H5Gcreate2(file.get(), "/error_estimates", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
    require(group.valid(), "cannot create /error_estimates");
    const h5::Handle dcpl = untimed(H5P_DATASET_CREATE);
    for (const auto& e : estimates) {
      const h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
      const h5::Handle dset(
          H5Dcreate2(group.get(), e.name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
          H5Dclose);
      require(dset.valid(), "cannot create error estimate " + e.name);
      require(H5Dwrite(dset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &e.value) >= 0,
              "cannot write error estimate " + e.name);
      write_string_attribute(dset.get(), "unit", e.unit);
      write_string_attribute(dset.get(), "description", e.description);
    }
  }
};

Writer::Writer(std::filesystem::path final_path, const Layout& layout)
    : impl_(std::make_unique<Impl>(std::move(final_path), layout)) {
  h5::silence_errors();
  if (impl_->final_path.has_parent_path()) std::filesystem::create_directories(impl_->final_path.parent_path());
  const h5::Handle fcpl = untimed(H5P_FILE_CREATE);
  H5Pset_userblock(fcpl.get(), seal::user_block_bytes);
  // Built in memory and written by write_binary_file at commit: HDF5 never touches the disk, so a
  // full disk is one checked write (exit 2, nothing published) and never a file HDF5 cannot close,
  // which crashed it at exit (H5F__close_cb from H5_term_library).
  const h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_fapl_core(fapl.get(), 1 << 20, /*backing_store=*/0);
  impl_->file = h5::Handle(H5Fcreate(impl_->final_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), H5Fclose);
  if (!impl_->file.valid())
    throw InputError(InputProblem{impl_->final_path.string(), "", "", "memory for the output's image"});
}

Writer::~Writer() = default;

const std::filesystem::path& Writer::final_path() const { return impl_->final_path; }

void Writer::write_raw(const std::string& path, DType type, const std::vector<long long>& dims, const void* data) {
  const DatasetSpec& spec = impl_->spec_for(path, type, dims);
  const std::vector<hsize_t> hdims(dims.begin(), dims.end());
  const h5::Handle space(H5Screate_simple(static_cast<int>(hdims.size()), hdims.data(), nullptr), H5Sclose);
  const h5::Handle dset = impl_->create_dataset(path, spec, h5::file_type(type), space.get(), hdims);
  require(H5Dwrite(dset.get(), h5::memory_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0,
          "cannot write dataset " + path);
  write_string_attribute(dset.get(), "unit", spec.unit);
}

void Writer::write(const std::string& path, const std::vector<double>& values) {
  write_raw(path, DType::f64, {static_cast<long long>(values.size())}, values.data());
}

void Writer::write_scalar(const std::string& path, double value) {
  const DatasetSpec& spec = impl_->spec_for(path, DType::f64, {});
  const h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const h5::Handle dset = impl_->create_dataset(path, spec, H5T_IEEE_F64LE, space.get(), {});
  require(H5Dwrite(dset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value) >= 0,
          "cannot write dataset " + path);
  write_string_attribute(dset.get(), "unit", spec.unit);
}

void Writer::write_string(const std::string& path, const std::string& text) {
  const DatasetSpec& spec = impl_->spec_for(path, DType::str, {});
  const h5::Handle type = h5::string_type();
  const h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const h5::Handle dset = impl_->create_dataset(path, spec, type.get(), space.get(), {});
  const char* chars = text.c_str();
  require(H5Dwrite(dset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &chars) >= 0, "cannot write dataset " + path);
}

void Writer::write_strings(const std::string& path, const std::vector<std::string>& texts) {
  const DatasetSpec& spec = impl_->spec_for(path, DType::str, {static_cast<long long>(texts.size())});
  const h5::Handle type = h5::string_type();
  const std::vector<hsize_t> dims{texts.size()};
  const h5::Handle space(H5Screate_simple(1, dims.data(), nullptr), H5Sclose);
  const h5::Handle dset = impl_->create_dataset(path, spec, type.get(), space.get(), dims);
  std::vector<const char*> chars;
  for (const auto& t : texts) chars.push_back(t.c_str());
  require(texts.empty() || H5Dwrite(dset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, chars.data()) >= 0,
          "cannot write dataset " + path);
}

void Writer::write_attribute(const std::string& object_path, const std::string& name, double value) {
  write_double_attribute(impl_->open_object(object_path).get(), name, value);
}

void Writer::write_attribute(const std::string& object_path, const std::string& name, const std::string& value) {
  write_string_attribute(impl_->open_object(object_path).get(), name, value);
}

void Writer::commit(const Provenance& provenance) {
  impl_->check_complete();
  impl_->write_provenance(provenance);
  require(H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL) >= 0, "cannot flush " + impl_->final_path.string());
  const ssize_t bytes = H5Fget_file_image(impl_->file.get(), nullptr, 0);
  require(bytes > 0, "cannot size the image of " + impl_->final_path.string());
  std::string image(static_cast<std::size_t>(bytes), '\0');
  require(H5Fget_file_image(impl_->file.get(), image.data(), image.size()) == bytes,
          "cannot take the image of " + impl_->final_path.string());
  impl_->file.reset();
  write_binary_file(impl_->final_path, seal::sealed(image));
}

}  // namespace tidepile::artifact
