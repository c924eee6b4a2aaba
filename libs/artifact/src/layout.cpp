#include "tidepile/artifact/layout.hpp"

#include <fmt/format.h>

#include "tidepile/core/json.hpp"

namespace tidepile::artifact {

std::string to_string(DType type) {
  switch (type) {
    case DType::f64:
      return "float64";
    case DType::f32:
      return "float32";
    case DType::i32:
      return "int32";
    case DType::i64:
      return "int64";
    case DType::u8:
      return "uint8";
    case DType::str:
      return "string";
  }
  return "?";
}

std::size_t element_bytes(DType type) {
  switch (type) {
    case DType::f64:
    case DType::i64:
      return 8;
    case DType::f32:
    case DType::i32:
      return 4;
    case DType::u8:
      return 1;
    case DType::str:
      break;
  }
  return 0;
}

bool path_matches(const std::string& pattern, const std::string& path) {
  std::size_t p = 0, q = 0;
  while (p < pattern.size() && q < path.size()) {
    if (pattern[p] == '*') {
      while (q < path.size() && path[q] != '/') ++q;
      ++p;
    } else if (pattern[p] == path[q]) {
      ++p;
      ++q;
    } else {
      return false;
    }
  }
  return p == pattern.size() && q == path.size();
}

const DatasetSpec* Layout::find(const std::string& path) const {
  for (const auto& spec : datasets)
    if (path_matches(spec.path, path)) return &spec;
  return nullptr;
}

std::string shape_text(const std::vector<long long>& shape) {
  if (shape.empty()) return "scalar";
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i)
    text += (i ? ", " : "") + (shape[i] < 0 ? std::string("N") : std::to_string(shape[i]));
  return text + ")";
}

std::string layout_to_json(const Layout& layout) {
  std::string out = fmt::format("{{\n  \"schema\": {},\n  \"version\": {},\n  \"description\": {},\n  \"datasets\": [",
                                json_quote(layout.schema), layout.version, json_quote(layout.doc));
  for (std::size_t i = 0; i < layout.datasets.size(); ++i) {
    const auto& d = layout.datasets[i];
    std::string shape = "[";
    for (std::size_t k = 0; k < d.shape.size(); ++k) shape += (k ? ", " : "") + std::to_string(d.shape[k]);
    shape += "]";
    out += fmt::format(
        "{}\n    {{\"path\": {}, \"dtype\": {}, \"shape\": {}, \"unit\": {}, \"required\": {}, \"compressed\": {}, "
        "\"description\": {}}}",
        i ? "," : "", json_quote(d.path), json_quote(to_string(d.dtype)), shape, json_quote(d.unit),
        d.required ? "true" : "false", d.compressed ? "true" : "false", json_quote(d.doc));
  }
  return out + "\n  ]\n}\n";
}

}  // namespace tidepile::artifact
