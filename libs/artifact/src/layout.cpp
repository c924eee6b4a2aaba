#include "tidepile/artifact/layout.hpp"

#include <fmt/format.h>

#include <algorithm>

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

namespace {
/// Whether `path` starts with `prefix`, a "*" in the prefix standing for one segment.
bool starts_with_pattern(const std::string& path, const std::string& prefix) {
  const bool group = !prefix.empty() && prefix.back() == '/';
  const std::string pattern = group ? prefix.substr(0, prefix.size() - 1) : prefix;
  const auto depth = static_cast<std::size_t>(std::count(pattern.begin(), pattern.end(), '/'));
  std::size_t cut = 0;
  for (std::size_t seen = 0; cut < path.size(); ++cut)
    if (path[cut] == '/' && ++seen > depth) break;
  if (group && cut == path.size()) return false;  // the group itself, or a shallower path
  return path_matches(pattern, path.substr(0, cut));
}
}  // namespace

Layout with_rows(Layout layout, const std::vector<std::pair<std::string, std::string>>& prefix_and_rows) {
  for (auto& spec : layout.datasets)
    for (const auto& [prefix, rows] : prefix_and_rows)
      if (!spec.shape.empty() && spec.shape[0] < 0 && starts_with_pattern(spec.path, prefix)) spec.rows = rows;
  return layout;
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
        "{}{}\"description\": {}}}",
        i ? "," : "", json_quote(d.path), json_quote(to_string(d.dtype)), shape, json_quote(d.unit),
        d.required ? "true" : "false", d.compressed ? "true" : "false",
        d.rows.empty() ? "" : "\"rows\": " + json_quote(d.rows) + ", ",
        d.nan_means_unknown ? "\"nan_means_unknown\": true, " : "", json_quote(d.doc));
  }
  return out + "\n  ]\n}\n";
}

}  // namespace tidepile::artifact
