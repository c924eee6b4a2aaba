#include "tidepile/core/text_file.hpp"

#include <fstream>
#include <sstream>

namespace tidepile {

std::optional<std::string> read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace tidepile
