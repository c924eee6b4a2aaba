#pragma once
// Every YAML map the project reads (stage parameter blocks, workflows) must name each key once:
// yaml-cpp keeps both entries of a repeated key, and a reader that loops over them lets the last
// win silently (a second stage of the same name was dropped).
#include <yaml-cpp/yaml.h>

#include <string>

namespace tidepile::artifact {

/// InputError naming `source`:line and the key when a map in `node` (at any depth) repeats a key
/// or has a key that is not a scalar.
void reject_repeated_keys(const YAML::Node& node, const std::string& source, const std::string& where = "");

}  // namespace tidepile::artifact
