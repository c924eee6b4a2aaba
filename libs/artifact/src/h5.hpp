#pragma once
#include <filesystem>
#include <string>
// Internal: RAII over HDF5 identifiers and the type mapping; the only file that knows the C API's shapes.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>

#include "tidepile/artifact/layout.hpp"

namespace tidepile::artifact::h5 {

/// Owns one hid_t and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  [[nodiscard]] hid_t get() const { return id_; }
  [[nodiscard]] bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// Little-endian file types: fixed on disk whatever the host, so bytes are portable.
hid_t file_type(DType type);
hid_t memory_type(DType type);
/// Variable-length UTF-8 string type (caller owns).
Handle string_type();
/// The DType of a dataset's stored type, if it is one tidepile writes.
bool dtype_of(hid_t type, DType& out);

/// Silences HDF5's own stderr error stack; tidepile reports errors itself.
void silence_errors();

/// Why HDF5 could not open `path`: "not a regular file", "cannot be read (<reason>)" or, when the
/// file is readable, "not an HDF5 file" (it was all reported as the last).
std::string why_unopenable(const std::filesystem::path& path);

}  // namespace tidepile::artifact::h5
