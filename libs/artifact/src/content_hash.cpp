#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "h5.hpp"
#include "seal.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"

namespace tidepile::artifact {

namespace {

struct Walk {
  hid_t file;
  Sha256 hash;
};

/// Feeds a type's class and size, its shape and its values (converted to the host's native
/// form of the stored little-endian type, so the hash does not depend on HDF5's byte layout).
void hash_values(Sha256& hash, hid_t stored_type, hid_t space, bool is_attribute, hid_t object) {
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  hsize_t count = 1;
  for (const auto d : dims) count *= d;
  hash.update(fmt::format("rank={};", rank));
  for (const auto d : dims) hash.update(fmt::format("{},", d));
  if (H5Tget_class(stored_type) == H5T_STRING) {
    const h5::Handle type = h5::string_type();
    std::vector<char*> texts(count, nullptr);
    if (is_attribute)
      H5Aread(object, type.get(), texts.data());
    else
      H5Dread(object, type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, texts.data());
    for (char* text : texts) {
      hash.update(fmt::format("str:{}:", text ? std::string(text).size() : 0)).update(text ? text : "");
      H5free_memory(text);
    }
    return;
  }
  const h5::Handle native(H5Tget_native_type(stored_type, H5T_DIR_ASCEND), H5Tclose);
  const std::size_t size = H5Tget_size(native.get());
  hash.update(fmt::format("class={};size={};", static_cast<int>(H5Tget_class(stored_type)), size));
  std::vector<unsigned char> bytes(count * size);
  if (is_attribute)
    H5Aread(object, native.get(), bytes.data());
  else if (count > 0)
    H5Dread(object, native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
  hash.update(bytes.data(), bytes.size());
}

void hash_attributes(Walk& walk, hid_t object, bool is_root) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
    static_cast<std::vector<std::string>*>(data)->emplace_back(name);
    return 0;
  };
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names);
  const auto& skipped = volatile_attributes();
  for (const auto& name : names) {
    if (is_root && std::find(skipped.begin(), skipped.end(), name) != skipped.end()) continue;
    const h5::Handle attr(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
    const h5::Handle type(H5Aget_type(attr.get()), H5Tclose);
    const h5::Handle space(H5Aget_space(attr.get()), H5Sclose);
    walk.hash.update("@" + name + "=");
    hash_values(walk.hash, type.get(), space.get(), true, attr.get());
  }
}

herr_t visit(hid_t, const char* name, const H5O_info_t* info, void* data) {
  auto& walk = *static_cast<Walk*>(data);
  const std::string path = name;
  const h5::Handle object(H5Oopen(walk.file, name, H5P_DEFAULT), H5Oclose);
  walk.hash.update(fmt::format("\n{}:{}:", path, static_cast<int>(info->type)));
  hash_attributes(walk, object.get(), path == ".");
  if (info->type == H5O_TYPE_DATASET) {
    const h5::Handle type(H5Dget_type(object.get()), H5Tclose);
    const h5::Handle space(H5Dget_space(object.get()), H5Sclose);
    hash_values(walk.hash, type.get(), space.get(), false, object.get());
  }
  return 0;
}

}  // namespace

std::string content_hash(const std::filesystem::path& path) {
  h5::silence_errors();
  seal::check_file(path, "tidepile");
  const h5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) throw InputError(InputProblem{path.string(), "", h5::why_unopenable(path), "an artifact"});
  Walk walk{file.get(), {}};
  H5Ovisit2(file.get(), H5_INDEX_NAME, H5_ITER_INC, visit, &walk, H5O_INFO_BASIC);
  return walk.hash.hex();
}

}  // namespace tidepile::artifact
