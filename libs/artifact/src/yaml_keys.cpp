#include "tidepile/artifact/yaml_keys.hpp"

#include <fmt/format.h>

#include <map>

#include "tidepile/core/error.hpp"

namespace tidepile::artifact {

void reject_repeated_keys(const YAML::Node& node, const std::string& source, const std::string& where) {
  if (node.IsSequence())
    for (std::size_t i = 0; i < node.size(); ++i)
      reject_repeated_keys(node[i], source, fmt::format("{}[{}]", where, i));
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& entry : node) {
    const int line = entry.first.Mark().line + 1;
    if (!entry.first.IsScalar())
      throw InputError(InputProblem{fmt::format("{}:{}", source, line), where.empty() ? "(key)" : where,
                                    "a key that is a list or a map", "a plain name as each key"});
    const std::string key = entry.first.Scalar();
    const std::string path = where.empty() ? key : where + "." + key;
    if (const auto [it, fresh] = first_line.emplace(key, line); !fresh)
      throw InputError(InputProblem{fmt::format("{}:{}", source, line), path,
                                    fmt::format("a second time (first on line {})", it->second), "each key once"});
    reject_repeated_keys(entry.second, source, path);
  }
}

}  // namespace tidepile::artifact
