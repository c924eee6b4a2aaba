#include "tidepile/cli/params.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "tidepile/artifact/yaml_keys.hpp"
#include "tidepile/core/closest.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/json.hpp"

namespace tidepile::cli {

namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

/// What a value of this spec must look like, for error messages and help.
std::string expectation(const ParamSpec& spec) {
  std::string unit = spec.unit.empty() || spec.unit == "1" ? "" : " in " + spec.unit;
  std::string range = spec.range.unbounded() ? "" : ", " + spec.range.text();
  switch (spec.type) {
    case ParamType::boolean:
      return "true or false";
    case ParamType::integer:
      return "an integer" + unit + range;
    case ParamType::real:
      return "a finite number" + unit + range;
    case ParamType::text:
      return "text";
    case ParamType::choice: {
      std::string list;
      for (const auto& c : spec.choices) list += (list.empty() ? "" : ", ") + c;
      return "one of " + list;
    }
    case ParamType::real_list:
      return "a list of finite numbers" + unit + range;
  }
  return "?";
}

[[noreturn]] void reject(const ParamSpec& spec, const std::string& source, const std::string& raw) {
  throw InputError(InputProblem{source, spec.key, "'" + raw + "'", expectation(spec)});
}

double parse_real(const ParamSpec& spec, const std::string& source, const std::string& raw) {
  const std::string text = trim(raw);
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(x) ||
      !spec.range.contains(x))
    reject(spec, source, raw);
  return x;
}

long long parse_integer(const ParamSpec& spec, const std::string& source, const std::string& raw) {
  const std::string text = trim(raw);
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !spec.range.contains(static_cast<double>(n)))
    reject(spec, source, raw);
  return n;
}

bool parse_bool(const ParamSpec& spec, const std::string& source, const std::string& raw) {
  const std::string text = trim(raw);
  if (text == "true" || text == "yes" || text == "on" || text == "1") return true;
  if (text == "false" || text == "no" || text == "off" || text == "0") return false;
  reject(spec, source, raw);
}

/// "[1, 2.5, 3]" or "1,2.5,3".
std::vector<std::string> split_list(const std::string& raw) {
  std::string text = trim(raw);
  if (!text.empty() && text.front() == '[' && text.back() == ']') text = text.substr(1, text.size() - 2);
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start <= text.size() && !trim(text).empty()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    items.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

Value parse_value(const ParamSpec& spec, const std::string& source, const std::string& raw) {
  switch (spec.type) {
    case ParamType::boolean:
      return parse_bool(spec, source, raw);
    case ParamType::integer:
      return parse_integer(spec, source, raw);
    case ParamType::real:
      return parse_real(spec, source, raw);
    case ParamType::text:
      return raw;
    case ParamType::choice:
      if (std::find(spec.choices.begin(), spec.choices.end(), trim(raw)) == spec.choices.end())
        reject(spec, source, raw);
      return trim(raw);
    case ParamType::real_list: {
      std::vector<double> values;
      for (const auto& item : split_list(raw)) {
        if (trim(item).empty()) reject(spec, source, raw);
        values.push_back(parse_real(spec, source, item));
      }
      return values;
    }
  }
  return raw;
}

std::string yaml_real(double x) {
  // PyYAML (YAML 1.1) reads "1e-10" as a string: always write a dot and a signed exponent.
  std::string text = fmt::format("{}", x);
  const auto e = text.find('e');
  if (e == std::string::npos) return text.find('.') == std::string::npos ? text + ".0" : text;
  std::string mantissa = text.substr(0, e), exponent = text.substr(e + 1);
  if (mantissa.find('.') == std::string::npos) mantissa += ".0";
  if (exponent.front() != '-' && exponent.front() != '+') exponent = "+" + exponent;
  return mantissa + "e" + exponent;
}

}  // namespace

std::string to_string(ParamType type) {
  switch (type) {
    case ParamType::boolean:
      return "bool";
    case ParamType::integer:
      return "integer";
    case ParamType::real:
      return "real";
    case ParamType::text:
      return "text";
    case ParamType::choice:
      return "choice";
    case ParamType::real_list:
      return "list of real";
  }
  return "?";
}

bool Range::contains(double x) const {
  const bool above = lo_open ? x > lo : x >= lo;
  const bool below = hi_open ? x < hi : x <= hi;
  return above && below;
}

bool Range::unbounded() const { return std::isinf(lo) && std::isinf(hi); }

std::string Range::text() const {
  if (unbounded()) return "any";
  if (std::isinf(hi)) return fmt::format("{} {}", lo_open ? ">" : ">=", lo);
  if (std::isinf(lo)) return fmt::format("{} {}", hi_open ? "<" : "<=", hi);
  return fmt::format("in {}{}, {}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
}

Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
Range closed(double lo, double hi) { return {lo, hi, false, false}; }
Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }

ParamTable& ParamTable::add(ParamSpec spec) {
  if (find(spec.key) != nullptr) throw Error(ExitCode::internal, "parameter declared twice: " + spec.key);
  specs_.push_back(std::move(spec));
  return *this;
}

ParamTable& ParamTable::real(std::string key, std::string unit, double default_value, std::string doc, Range range) {
  return add({std::move(key), ParamType::real, std::move(unit), default_value, range, {}, std::move(doc)});
}
ParamTable& ParamTable::integer(std::string key, std::string unit, long long default_value, std::string doc,
                                Range range) {
  return add({std::move(key), ParamType::integer, std::move(unit), default_value, range, {}, std::move(doc)});
}
ParamTable& ParamTable::flag(std::string key, bool default_value, std::string doc) {
  return add({std::move(key), ParamType::boolean, "", default_value, {}, {}, std::move(doc)});
}
ParamTable& ParamTable::text(std::string key, std::string default_value, std::string doc) {
  return add({std::move(key), ParamType::text, "", std::move(default_value), {}, {}, std::move(doc)});
}
ParamTable& ParamTable::choice(std::string key, std::string default_value, std::vector<std::string> choices,
                               std::string doc) {
  return add({std::move(key), ParamType::choice, "", std::move(default_value), {}, std::move(choices), std::move(doc)});
}
ParamTable& ParamTable::real_list(std::string key, std::string unit, std::vector<double> default_value, std::string doc,
                                  Range range) {
  return add(
      {std::move(key), ParamType::real_list, std::move(unit), std::move(default_value), range, {}, std::move(doc)});
}

const ParamSpec* ParamTable::find(const std::string& key) const {
  const auto it = std::find_if(specs_.begin(), specs_.end(), [&](const ParamSpec& s) { return s.key == key; });
  return it == specs_.end() ? nullptr : &*it;
}

std::optional<std::string> ParamTable::closest(const std::string& key) const {
  std::vector<std::string> keys;
  for (const auto& spec : specs_) keys.push_back(spec.key);
  return closest_name(key, keys);
}

Params::Params(const ParamTable& table) : table_(table) {
  for (const auto& spec : table.specs()) values_[spec.key] = spec.default_value;
}

void Params::set(const std::string& key, const std::string& raw, const std::string& source) {
  const ParamSpec* spec = table_.find(key);
  if (spec == nullptr) {
    const auto suggestion = table_.closest(key);
    throw InputError(InputProblem{source, key, "an unknown parameter",
                                  suggestion ? "a declared parameter (did you mean '" + *suggestion + "'?)"
                                             : "a declared parameter (see --help)"});
  }
  values_[key] = parse_value(*spec, source, raw);
  overridden_[key] = true;
}

void Params::apply_yaml(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(InputProblem{fmt::format("{}:{}", source, e.mark.line + 1), "", "invalid YAML (" + e.msg + ")",
                                  "a YAML map of parameter: value"});
  }
  if (root.IsNull()) return;
  if (!root.IsMap())
    throw InputError(InputProblem{source, "", "a YAML " + std::string(root.IsSequence() ? "list" : "scalar"),
                                  "a map of parameter: value"});
  artifact::reject_repeated_keys(root, source);
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    const std::string where = fmt::format("{}:{}", source, entry.first.Mark().line + 1);
    const YAML::Node& node = entry.second;
    std::string raw;
    if (node.IsSequence()) {
      for (const auto& item : node) raw += (raw.empty() ? "" : ",") + (item.IsScalar() ? item.Scalar() : "?");
      if (const ParamSpec* spec = table_.find(key); spec && spec->type != ParamType::real_list)
        reject(*spec, where, "[" + raw + "]");
    } else if (node.IsScalar()) {
      raw = node.Scalar();
    } else {
      raw = node.IsNull() ? "null" : "a map";
    }
    set(key, raw, where);
  }
}

void Params::apply_assignment(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(InputProblem{"command line", "--set", "'" + assignment + "'", "key=value"});
  set(trim(assignment.substr(0, eq)), assignment.substr(eq + 1), "command line --set");
}

const Value& Params::value(const std::string& key, ParamType expected) const {
  const ParamSpec* spec = table_.find(key);
  if (spec == nullptr || (spec->type != expected && !(expected == ParamType::text && spec->type == ParamType::choice)))
    throw Error(ExitCode::internal,
                fmt::format("parameter '{}' read as {} but declared otherwise", key, to_string(expected)));
  return values_.at(key);
}

double Params::real(const std::string& key) const { return std::get<double>(value(key, ParamType::real)); }
long long Params::integer(const std::string& key) const { return std::get<long long>(value(key, ParamType::integer)); }
bool Params::flag(const std::string& key) const { return std::get<bool>(value(key, ParamType::boolean)); }
const std::string& Params::text(const std::string& key) const {
  return std::get<std::string>(value(key, ParamType::text));
}
const std::vector<double>& Params::real_list(const std::string& key) const {
  return std::get<std::vector<double>>(value(key, ParamType::real_list));
}
bool Params::is_default(const std::string& key) const { return !overridden_.count(key); }

void Params::require_selected(const std::vector<std::string>& keys, const std::string& selector,
                              const std::string& value) const {
  if (text(selector) == value) return;
  for (const auto& key : keys)
    if (!is_default(key))
      throw InputError(InputProblem{"parameters", key,
                                    cli::value_text(values_.at(key)) + " with " + selector + "=" + text(selector),
                                    selector + "=" + value + " to use it (it is ignored otherwise), or leave it out"});
}

std::string value_text(const Value& value) {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(long long n) const { return std::to_string(n); }
    std::string operator()(double x) const { return yaml_real(x); }
    std::string operator()(const std::string& s) const {
      YAML::Emitter out;
      out << s;
      return out.c_str();
    }
    std::string operator()(const std::vector<double>& list) const {
      std::string text = "[";
      for (std::size_t i = 0; i < list.size(); ++i) text += (i ? ", " : "") + yaml_real(list[i]);
      return text + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

std::string Params::value_text(const std::string& key) const {
  if (table_.find(key) == nullptr) throw Error(ExitCode::internal, "value_text: no parameter " + key);
  return cli::value_text(values_.at(key));
}

std::string Params::to_yaml() const {
  std::string out;
  for (const auto& spec : table_.specs()) {
    const std::string unit = spec.unit.empty() ? "" : "[" + spec.unit + "] ";
    out += fmt::format("{}: {}  # {}{}\n", spec.key, cli::value_text(values_.at(spec.key)), unit, spec.doc);
  }
  return out;
}

std::string params_json_schema(const std::string& title, const ParamTable& table) {
  std::string out = fmt::format(
      "{{\n  \"$schema\": \"https://json-schema.org/draft/2020-12/schema\",\n  \"title\": {},\n"
      "  \"type\": \"object\",\n  \"additionalProperties\": false,\n  \"properties\": {{",
      json_quote(title));
  bool first = true;
  for (const auto& spec : table.specs()) {
    std::string body;
    const auto bounds = [&](const std::string& prefix) {
      std::string b;
      if (!std::isinf(spec.range.lo))
        b += fmt::format(", {}\"{}\": {}", prefix, spec.range.lo_open ? "exclusiveMinimum" : "minimum",
                         json_number(spec.range.lo));
      if (!std::isinf(spec.range.hi))
        b += fmt::format(", {}\"{}\": {}", prefix, spec.range.hi_open ? "exclusiveMaximum" : "maximum",
                         json_number(spec.range.hi));
      return b;
    };
    switch (spec.type) {
      case ParamType::boolean:
        body = "\"type\": \"boolean\"";
        break;
      case ParamType::integer:
        body = "\"type\": \"integer\"" + bounds("");
        break;
      case ParamType::real:
        body = "\"type\": \"number\"" + bounds("");
        break;
      case ParamType::text:
        body = "\"type\": \"string\"";
        break;
      case ParamType::choice: {
        body = "\"enum\": [";
        for (std::size_t i = 0; i < spec.choices.size(); ++i) body += (i ? ", " : "") + json_quote(spec.choices[i]);
        body += "]";
        break;
      }
      case ParamType::real_list: {
        std::string items = bounds("");
        body = "\"type\": \"array\", \"items\": {\"type\": \"number\"" + items + "}";
        break;
      }
    }
    std::string default_json = value_text(spec.default_value);
    if (spec.type == ParamType::text || spec.type == ParamType::choice)
      default_json = json_quote(std::get<std::string>(spec.default_value));
    out += fmt::format("{}\n    {}: {{{}, \"default\": {}, \"x-unit\": {}, \"description\": {}}}", first ? "" : ",",
                       json_quote(spec.key), body, default_json, json_quote(spec.unit), json_quote(spec.doc));
    first = false;
  }
  return out + "\n  }\n}\n";
}

}  // namespace tidepile::cli
