#pragma once
#include <optional>
#include <string>
#include <vector>

namespace tidepile {

/// The candidate nearest to `word` in edit distance, when one is near enough to be a typo of it
/// (at most max(2, |word|/3) edits): what a "did you mean" suggests.
std::optional<std::string> closest_name(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace tidepile
