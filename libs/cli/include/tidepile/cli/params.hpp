#pragma once
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace tidepile::cli {

enum class ParamType { boolean, integer, real, text, choice, real_list };
std::string to_string(ParamType type);

using Value = std::variant<bool, long long, double, std::string, std::vector<double>>;

/// Allowed interval for a number (and for each element of a list); open or closed ends.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;
  [[nodiscard]] bool contains(double x) const;
  [[nodiscard]] std::string text() const;  ///< e.g. "> 0", "in [0, 1]", "any"
  [[nodiscard]] bool unbounded() const;
};
Range positive();
Range non_negative();
Range closed(double lo, double hi);
Range at_least(double lo);

/// One parameter, declared once: the declaration drives parsing, validation, --help,
/// the JSON Schema in schemas/ and what the artifact records.
struct ParamSpec {
  std::string key;
  ParamType type = ParamType::real;
  std::string unit;  ///< SI unit text, "1" for dimensionless, "" for text and flags
  Value default_value;
  Range range;
  std::vector<std::string> choices;  ///< for ParamType::choice
  std::string doc;                   ///< one line
};

/// The parameter table of one stage: its defaults live here and nowhere else.
class ParamTable {
 public:
  ParamTable& real(std::string key, std::string unit, double default_value, std::string doc, Range range = {});
  ParamTable& integer(std::string key, std::string unit, long long default_value, std::string doc, Range range = {});
  ParamTable& flag(std::string key, bool default_value, std::string doc);
  ParamTable& text(std::string key, std::string default_value, std::string doc);
  ParamTable& choice(std::string key, std::string default_value, std::vector<std::string> choices, std::string doc);
  ParamTable& real_list(std::string key, std::string unit, std::vector<double> default_value, std::string doc,
                        Range range = {});

  [[nodiscard]] const std::vector<ParamSpec>& specs() const { return specs_; }
  [[nodiscard]] const ParamSpec* find(const std::string& key) const;
  /// The declared key closest to `key` (edit distance), for "did you mean" messages.
  [[nodiscard]] std::optional<std::string> closest(const std::string& key) const;

 private:
  ParamTable& add(ParamSpec spec);
  std::vector<ParamSpec> specs_;
};

/// Resolved parameter values: defaults, then the --config file, then --set, each validated.
class Params {
 public:
  explicit Params(const ParamTable& table);
  /// Overrides from a YAML map (a stage's --config file or a workflow's parameter block).
  /// `source` names the origin in error messages ("run.yaml").
  void apply_yaml(const std::string& yaml_text, const std::string& source);
  /// One "key=value" override from the command line.
  void apply_assignment(const std::string& assignment);

  [[nodiscard]] double real(const std::string& key) const;
  [[nodiscard]] long long integer(const std::string& key) const;
  [[nodiscard]] bool flag(const std::string& key) const;
  [[nodiscard]] const std::string& text(const std::string& key) const;  ///< text and choice
  [[nodiscard]] const std::vector<double>& real_list(const std::string& key) const;
  [[nodiscard]] bool is_default(const std::string& key) const;
  /// The value of `key` as YAML writes it (value_text).
  [[nodiscard]] std::string value_text(const std::string& key) const;
  /// InputError when one of `keys` was given although it is read only when `selector` is
  /// `value` (a custom material's constants with a named material: silently ignored before).
  void require_selected(const std::vector<std::string>& keys, const std::string& selector,
                        const std::string& value) const;

  /// The resolved values as YAML, in declaration order, each with its unit and doc as a comment.
  [[nodiscard]] std::string to_yaml() const;
  [[nodiscard]] const ParamTable& table() const { return table_; }

 private:
  void set(const std::string& key, const std::string& raw, const std::string& source);
  const Value& value(const std::string& key, ParamType expected) const;
  const ParamTable& table_;
  std::map<std::string, Value> values_;
  std::map<std::string, bool> overridden_;
};

/// JSON Schema (draft 2020-12) of a stage's parameter block.
std::string params_json_schema(const std::string& title, const ParamTable& table);
/// Text of a value as it appears in YAML and help ("1.0e-4", "[1, 2]", "true").
std::string value_text(const Value& value);

}  // namespace tidepile::cli
