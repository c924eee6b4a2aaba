#pragma once
#include <string>
#include <string_view>

namespace tidepile {
/// A JSON string literal (quotes and escapes) for the few JSON documents tidepile emits
/// (schemas, manifests); they are assembled by hand, so escaping lives here only.
std::string json_quote(std::string_view text);
/// A JSON number that round-trips the double ("null" for non-finite values, which JSON lacks).
std::string json_number(double value);
}  // namespace tidepile
