#include "tidepile/workflow/workflow_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "tidepile/artifact/yaml_keys.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/text_file.hpp"

namespace tidepile::workflow {

namespace {

const std::regex& name_pattern() {
  static const std::regex pattern("^[a-z][a-z0-9_]*$");
  return pattern;
}

struct Context {
  std::string source;
  std::filesystem::path base_dir;
  [[nodiscard]] std::string at(const YAML::Node& node) const {
    return fmt::format("{}:{}", source, node.Mark().line + 1);
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& found,
                         const std::string& expected) const {
    throw InputError(InputProblem{at(node), key, found, expected});
  }
};

std::string describe(const YAML::Node& node) {
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a map";
  return "nothing";
}

/// The text of a node that must be a scalar (a list or a map there was exit 1 from yaml-cpp).
std::string scalar_text(const Context& ctx, const YAML::Node& node, const std::string& key,
                        const std::string& expected) {
  if (!node.IsScalar()) ctx.fail(node, key, describe(node), expected);
  return node.Scalar();
}

void check_keys(const Context& ctx, const YAML::Node& map, const std::string& where,
                const std::set<std::string>& allowed) {
  for (const auto& entry : map) {
    const std::string key = entry.first.as<std::string>();
    if (allowed.count(key)) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    ctx.fail(entry.first, where + key, "an unknown key", "one of " + list);
  }
}

/// A parameter's value as the YAML text of one flow node, written by yaml-cpp's emitter (never by
/// concatenation): a scalar "[draft] x" stays a scalar, and a value with a line break cannot add
/// keys to the stage's parameter block (issue 29, item 10).
std::string value_text(const Context& ctx, const YAML::Node& node, const std::string& key) {
  const auto scalar = [](const std::string& text) {
    YAML::Emitter e;
    if (text.find_first_of("\n\r\t") != std::string::npos) e << YAML::DoubleQuoted;  // one line, escaped
    e << text;
    return std::string(e.c_str());
  };
  if (node.IsScalar()) return scalar(node.Scalar());
  if (node.IsSequence()) {
    std::string text = "[";
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (!node[i].IsScalar()) ctx.fail(node[i], key, describe(node[i]), "a list of scalars");
      text += (i ? ", " : "") + scalar(node[i].Scalar());
    }
    return text + "]";
  }
  ctx.fail(node, key, describe(node), "a scalar or a list of scalars");
}

std::vector<Axis> parse_matrix(const Context& ctx, const YAML::Node& node) {
  std::vector<Axis> axes;
  if (!node) return axes;
  if (!node.IsMap()) ctx.fail(node, "matrix", describe(node), "a map of axis: [values]");
  for (const auto& entry : node) {
    Axis axis{entry.first.as<std::string>(), {}};
    if (!std::regex_match(axis.name, name_pattern()))
      ctx.fail(entry.first, "matrix." + axis.name, "'" + axis.name + "'", "an axis name of [a-z0-9_]");
    if (!entry.second.IsSequence() || entry.second.size() == 0)
      ctx.fail(entry.second, "matrix." + axis.name, describe(entry.second), "a non-empty list of values");
    // A value becomes part of file names (outputs/<stage>/<axis=value>.h5, labels): no '/', no
    // leading '.', nothing a shell or a path would read otherwise.
    static const std::regex safe_value(R"([A-Za-z0-9_+-][A-Za-z0-9_.+-]*)");
    for (const auto& v : entry.second) {
      if (!v.IsScalar()) ctx.fail(v, "matrix." + axis.name, describe(v), "scalar values");
      if (!std::regex_match(v.Scalar(), safe_value))
        ctx.fail(v, "matrix." + axis.name, "'" + v.Scalar() + "'",
                 "a value of letters, digits and _ . + - (not starting with '.'): it names files");
      axis.values.push_back(v.Scalar());
    }
    axes.push_back(std::move(axis));
  }
  return axes;
}

std::vector<Lookup> parse_lookups(const Context& ctx, const YAML::Node& node, const std::vector<Axis>& matrix) {
  std::vector<Lookup> lookups;
  if (!node) return lookups;
  if (!node.IsMap()) ctx.fail(node, "lookup", describe(node), "a map of name: {by: AXIS, values: {VALUE: TEXT}}");
  for (const auto& entry : node) {
    Lookup l{entry.first.as<std::string>(), {}, {}};
    const std::string key = "lookup." + l.name;
    if (!std::regex_match(l.name, name_pattern()))
      ctx.fail(entry.first, key, "'" + l.name + "'", "a name of [a-z0-9_]");
    if (!entry.second.IsMap()) ctx.fail(entry.second, key, describe(entry.second), "a map with by and values");
    check_keys(ctx, entry.second, key + ".", {"by", "values"});
    const YAML::Node by = entry.second["by"], values = entry.second["values"];
    l.by = by ? scalar_text(ctx, by, key + ".by", "a matrix axis") : "";
    const auto axis = std::find_if(matrix.begin(), matrix.end(), [&](const Axis& a) { return a.name == l.by; });
    if (axis == matrix.end())
      ctx.fail(by ? by : entry.second, key + ".by", by ? describe(by) : "nothing", "a matrix axis");
    if (std::any_of(matrix.begin(), matrix.end(), [&](const Axis& a) { return a.name == l.name; }))
      ctx.fail(entry.first, key, "'" + l.name + "'", "a name that is not a matrix axis");
    if (!values || !values.IsMap())
      ctx.fail(values ? values : entry.second, key + ".values", values ? describe(values) : "nothing",
               "a map of axis value: text");
    for (const auto& v : values) {
      const std::string value = v.first.as<std::string>();
      if (std::find(axis->values.begin(), axis->values.end(), value) == axis->values.end())
        ctx.fail(v.first, key + ".values", "'" + value + "'", "a value of matrix." + l.by);
      l.values[value] = value_text(ctx, v.second, key + ".values." + value);
    }
    for (const auto& value : axis->values)
      if (!l.values.count(value))
        ctx.fail(values, key + ".values", "no entry for '" + value + "'", "one per value of matrix." + l.by);
    lookups.push_back(std::move(l));
  }
  return lookups;
}

InputRef parse_input(const Context& ctx, const YAML::Node& node, const std::string& key) {
  if (node.IsScalar()) {
    if (!std::regex_match(node.Scalar(), name_pattern()))
      ctx.fail(node, key, describe(node), "a stage name, {file: PATH} or {gather: STAGE}");
    return {node.Scalar(), {}};
  }
  if (node.IsMap() && node.size() == 1 && node["file"] && node["file"].IsScalar()) {
    std::filesystem::path file = node["file"].Scalar();
    if (file.is_relative()) file = ctx.base_dir / file;
    return {"", std::filesystem::absolute(file).lexically_normal()};
  }
  if (node.IsMap() && node.size() == 1 && node["gather"] && node["gather"].IsScalar() &&
      std::regex_match(node["gather"].Scalar(), name_pattern()))
    return {node["gather"].Scalar(), {}, true};
  ctx.fail(node, key, describe(node), "a stage name, {file: PATH} or {gather: STAGE}");
}

/// node[key] as a number > 0; 0 when absent.
double positive_number(const Context& ctx, const YAML::Node& node, const std::string& where, const char* key,
                       const char* expected) {
  const auto value = node[key];
  if (!value) return 0;
  double x = 0;
  if (!value.IsScalar() || !YAML::convert<double>::decode(value, x) || !(x > 0))
    ctx.fail(value, where + key, describe(value), expected);
  return x;
}

StageDecl parse_stage(const Context& ctx, const std::string& name, const YAML::Node& node) {
  const std::string where = "stages." + name + ".";
  if (!std::regex_match(name, name_pattern()))
    ctx.fail(node, "stages." + name, "'" + name + "'", "a stage name of [a-z0-9_]");
  if (!node.IsMap()) ctx.fail(node, "stages." + name, describe(node), "a map with run, params, inputs");
  check_keys(ctx, node, where,
             {"run", "params", "inputs", "over", "threads", "memory_mb", "time_limit_s", "resubmits"});
  StageDecl s;
  s.name = name;
  s.line = node.Mark().line + 1;
  if (!node["run"] || !node["run"].IsScalar())
    ctx.fail(node, where + "run", node["run"] ? describe(node["run"]) : "nothing",
             "the stage's executable name, e.g. sandpile");
  s.run = node["run"].Scalar();
  if (const auto params = node["params"]) {
    if (!params.IsMap()) ctx.fail(params, where + "params", describe(params), "a map of parameter: value");
    for (const auto& entry : params) {
      const std::string key = entry.first.as<std::string>();
      s.params.emplace_back(key, value_text(ctx, entry.second, where + "params." + key));
    }
  }
  if (const auto inputs = node["inputs"]) {
    if (!inputs.IsMap())
      ctx.fail(inputs, where + "inputs", describe(inputs), "a map of input: stage, {file: PATH} or {gather: STAGE}");
    for (const auto& entry : inputs) {
      const std::string key = entry.first.as<std::string>();
      s.inputs[key] = parse_input(ctx, entry.second, where + "inputs." + key);
    }
  }
  if (const auto over = node["over"]) {
    if (!over.IsSequence()) ctx.fail(over, where + "over", describe(over), "a list of matrix axes");
    for (const auto& axis : over) s.over.push_back(scalar_text(ctx, axis, where + "over", "a matrix axis name"));
  }
  if (const auto threads = node["threads"]) {
    int n = 0;
    if (!threads.IsScalar() || !YAML::convert<int>::decode(threads, n) || n < 1)
      ctx.fail(threads, where + "threads", describe(threads), "an integer >= 1");
    s.threads = n;
  }
  s.batch.memory_mb = positive_number(ctx, node, where, "memory_mb", "a memory in MiB > 0");
  s.batch.time_limit_s = positive_number(ctx, node, where, "time_limit_s", "a time limit in s > 0");
  if (const auto resubmits = node["resubmits"]) {
    if (!resubmits.IsScalar() || !YAML::convert<int>::decode(resubmits, s.batch.resubmits) || s.batch.resubmits < 0)
      ctx.fail(resubmits, where + "resubmits", describe(resubmits), "an integer >= 0");
  }
  return s;
}

void check_references(const Context& ctx, const Workflow& wf, const YAML::Node& stages) {
  std::set<std::string> axes;
  for (const auto& a : wf.matrix) axes.insert(a.name);
  for (const auto& s : wf.stages) {
    const YAML::Node node = stages[s.name];
    for (const auto& [input, ref] : s.inputs)
      if (!ref.is_file() && wf.find(ref.stage) == nullptr)
        ctx.fail(node["inputs"][input], "stages." + s.name + ".inputs." + input, "'" + ref.stage + "'",
                 "the name of a stage of this workflow (dangling input)");
    for (const auto& [key, text] : s.params)
      for (const auto& axis : placeholders(text))
        if (!axes.count(axis) && wf.find_lookup(axis) == nullptr)
          ctx.fail(node["params"][key], "stages." + s.name + ".params." + key, "${" + axis + "}",
                   "a matrix axis (declared under matrix:) or a lookup (under lookup:)");
    for (const auto& axis : s.over)
      if (!axes.count(axis)) ctx.fail(node["over"], "stages." + s.name + ".over", "'" + axis + "'", "a matrix axis");
  }
}

}  // namespace

const StageDecl* Workflow::find(const std::string& stage) const {
  for (const auto& s : stages)
    if (s.name == stage) return &s;
  return nullptr;
}

const Lookup* Workflow::find_lookup(const std::string& lookup) const {
  for (const auto& l : lookups)
    if (l.name == lookup) return &l;
  return nullptr;
}

std::map<std::string, std::string> Workflow::with_lookups(std::map<std::string, std::string> binding) const {
  for (const auto& l : lookups)
    if (const auto it = binding.find(l.by); it != binding.end()) binding[l.name] = l.values.at(it->second);
  return binding;
}

std::vector<std::string> placeholders(const std::string& text) {
  static const std::regex pattern(R"(\$\{([A-Za-z0-9_]+)\})");
  std::vector<std::string> names;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), pattern); it != std::sregex_iterator(); ++it)
    names.push_back((*it)[1]);
  return names;
}

std::string substitute(const std::string& text, const std::map<std::string, std::string>& binding) {
  std::string out = text;
  for (const auto& [axis, value] : binding) {
    const std::string token = "${" + axis + "}";
    for (auto pos = out.find(token); pos != std::string::npos; pos = out.find(token, pos + value.size()))
      out.replace(pos, token.size(), value);
  }
  return out;
}

Workflow parse_workflow(const std::string& yaml_text, const std::string& source, const std::string& name,
                        const std::filesystem::path& base_dir) {
  const Context ctx{source, base_dir};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw InputError(InputProblem{fmt::format("{}:{}", source, e.mark.line + 1), "", "invalid YAML (" + e.msg + ")",
                                  "a workflow (schemas/workflow.schema.json)"});
  }
  if (!root.IsMap()) ctx.fail(root, "", describe(root), "a workflow map with version and stages");
  artifact::reject_repeated_keys(root, source);
  check_keys(ctx, root, "", {"version", "description", "store", "matrix", "lookup", "stages"});
  if (!root["version"] || !root["version"].IsScalar() || root["version"].Scalar() != "1")
    ctx.fail(root["version"] ? root["version"] : root, "version",
             root["version"] ? describe(root["version"]) : "nothing", "1");
  Workflow wf;
  wf.source = source;
  wf.name = name;
  wf.description = root["description"] ? scalar_text(ctx, root["description"], "description", "a text") : "";
  // `store:` is the workflow's own (beside its file); without one, ./.tidepile of the directory
  // tidepile runs in, the same for a workflow file and for the embedded default (issue 30)
  wf.store = root["store"] ? base_dir / scalar_text(ctx, root["store"], "store", "a directory path")
                           : std::filesystem::current_path() / ".tidepile";
  wf.matrix = parse_matrix(ctx, root["matrix"]);
  wf.lookups = parse_lookups(ctx, root["lookup"], wf.matrix);
  const YAML::Node stages = root["stages"];
  if (!stages || !stages.IsMap() || stages.size() == 0)
    ctx.fail(stages ? stages : root, "stages", stages ? describe(stages) : "nothing", "a non-empty map of stages");
  for (const auto& entry : stages) wf.stages.push_back(parse_stage(ctx, entry.first.as<std::string>(), entry.second));
  check_references(ctx, wf, stages);
  return wf;
}

Workflow load_workflow(const std::filesystem::path& file) {
  const auto text = read_text_file(file);
  if (!text) throw InputError(InputProblem{file.string(), "", "no readable file", "a workflow YAML file"});
  const auto dir = std::filesystem::absolute(file).parent_path();
  return parse_workflow(*text, file.string(), file.stem().string(), dir);
}

void restrict_matrix(Workflow& wf, const std::string& restriction) {
  const auto eq = restriction.find('=');
  const std::string name = restriction.substr(0, eq);
  const auto axis = std::find_if(wf.matrix.begin(), wf.matrix.end(), [&](const Axis& a) { return a.name == name; });
  std::string axes;
  for (const auto& a : wf.matrix) axes += (axes.empty() ? "" : ", ") + a.name;
  if (eq == std::string::npos || axis == wf.matrix.end())
    throw InputError(InputProblem{"command line", "--only", "'" + restriction + "'",
                                  "AXIS=VALUE[,VALUE...] with AXIS a matrix axis of " + wf.source + " (" +
                                      (axes.empty() ? "it has none" : axes) + ")"});
  std::set<std::string> wanted;
  std::stringstream list(restriction.substr(eq + 1));
  for (std::string value; std::getline(list, value, ',');) {
    if (std::find(axis->values.begin(), axis->values.end(), value) == axis->values.end())
      throw InputError(InputProblem{"command line", "--only " + name, "'" + value + "'",
                                    "a value of matrix." + name + " in " + wf.source});
    wanted.insert(value);
  }
  if (wanted.empty())
    throw InputError(
        InputProblem{"command line", "--only " + name, "no value", "at least one value of matrix." + name});
  std::vector<std::string> kept;  // in the declared order, whatever order the command line gave
  for (const auto& value : axis->values)
    if (wanted.count(value)) kept.push_back(value);
  axis->values = kept;
  wf.name += "." + name;
  for (const auto& value : kept) wf.name += "-" + value;
}

}  // namespace tidepile::workflow
