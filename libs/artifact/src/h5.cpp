#include "h5.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tidepile::artifact::h5 {

hid_t file_type(DType type) {
  switch (type) {
    case DType::f64:
      return H5T_IEEE_F64LE;
    case DType::f32:
      return H5T_IEEE_F32LE;
    case DType::i32:
      return H5T_STD_I32LE;
    case DType::i64:
      return H5T_STD_I64LE;
    case DType::u8:
      return H5T_STD_U8LE;
    case DType::str:
      break;
  }
  return H5I_INVALID_HID;
}

hid_t memory_type(DType type) {
  switch (type) {
    case DType::f64:
      return H5T_NATIVE_DOUBLE;
    case DType::f32:
      return H5T_NATIVE_FLOAT;
    case DType::i32:
      return H5T_NATIVE_INT32;
    case DType::i64:
      return H5T_NATIVE_INT64;
    case DType::u8:
      return H5T_NATIVE_UINT8;
    case DType::str:
      break;
  }
  return H5I_INVALID_HID;
}

Handle string_type() {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

bool dtype_of(hid_t type, DType& out) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (cls == H5T_STRING) {
    out = DType::str;
    return true;
  }
  if (cls == H5T_FLOAT) {
    if (size == 8)
      out = DType::f64;
    else if (size == 4)
      out = DType::f32;
    else
      return false;
    return true;
  }
  if (cls == H5T_INTEGER) {
    const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
    if (is_signed && size == 4)
      out = DType::i32;
    else if (is_signed && size == 8)
      out = DType::i64;
    else if (!is_signed && size == 1)
      out = DType::u8;
    else
      return false;
    return true;
  }
  return false;
}

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::string why_unopenable(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) return "not a regular file";
  if (::access(path.c_str(), R_OK) != 0) return std::string("cannot be read (") + std::strerror(errno) + ")";
  return "not an HDF5 file";
}

}  // namespace tidepile::artifact::h5
