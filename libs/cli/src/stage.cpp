#include "tidepile/cli/stage.hpp"

#include <omp.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <sstream>

#include "tidepile/artifact/reader.hpp"
#include "tidepile/cli/command_line.hpp"
#include "tidepile/core/error.hpp"
#include "tidepile/core/hash.hpp"
#include "tidepile/core/json.hpp"
#include "tidepile/core/log.hpp"
#include "tidepile/core/text_file.hpp"
#include "tidepile/core/version.hpp"

namespace tidepile::cli {

namespace {

struct CommandLine {
  std::string config;
  std::vector<std::string> sets;
  std::vector<std::string> parameter_flags;  ///< KEY=VALUE from --KEY VALUE, applied before --set
  std::vector<std::string> ins;
  std::string out;
  int threads = 0;
  std::string log_level = "info";
  bool quiet = false;
  bool version = false;
  bool print_params = false;
  std::string emit_schema;
  std::map<std::string, std::vector<std::string>> extra;
};

std::string read_config(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError(InputProblem{path, "--config", std::filesystem::is_directory(path) ? "a directory" : "no file",
                                  "a YAML parameter file"});
  const auto text = read_text_file(path);
  if (!text) throw InputError(InputProblem{path, "--config", "no readable file", "a YAML parameter file"});
  return *text;
}

std::string footer(const StageSpec& spec) {
  std::string text = "\n" + spec.description +
                     "\n\nParameters (set with --set KEY=VALUE, --KEY VALUE or in --config FILE):\n" +
                     parameter_help(spec.params);
  if (!spec.inputs.empty()) {
    text += "\nInputs (--in NAME=PATH):\n";
    for (const auto& in : spec.inputs)
      text += fmt::format("  {:<18} {} artifact{}: {}\n", in.name + (in.many ? "[tag]" : ""), in.schema,
                          in.many       ? " (any number; a workflow's {gather: STAGE})"
                          : in.required ? ""
                                        : " (optional)",
                          in.doc);
  }
  return text +
         "\nExit codes: 0 success, 2 bad input or numerical failure (the message says which), 1 internal error.\n";
}

void add_options(CLI::App& app, CommandLine& cl, const StageSpec& spec) {
  app.add_option("--config", cl.config, "YAML file with this stage's parameter block (key: value)");
  app.add_option("--set", cl.sets, "Override one parameter, KEY=VALUE (repeatable; applied after --config)");
  if (!spec.inputs.empty()) app.add_option("--in", cl.ins, "Input artifact, NAME=PATH (repeatable; names below)");
  if (spec.output != nullptr) app.add_option("--out", cl.out, "Output artifact path")->default_str(spec.default_output);
  app.add_option("--threads", cl.threads,
                 "OpenMP threads at most (0: all available). Results do not depend on it; the engine runs each chunk "
                 "of steps on the full team or one thread, whichever its wall time says is faster (shared cores: "
                 "docs/BENCHMARKS.md)")
      ->default_str("0")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", cl.log_level, "trace, debug, info, warn, error or off")->default_str("info");
  app.add_flag("--quiet", cl.quiet, "Only warnings and errors (same as --log-level warn)");
  app.add_flag("--version", cl.version, "Print the version and exit");
  app.add_flag("--print-params", cl.print_params, "Print the resolved parameters as YAML, with units, and exit");
  app.add_option("--emit-schema", cl.emit_schema,
                 "Print a JSON schema and exit: 'params', 'artifact' or 'inputs' (the --in names it takes)")
      ->check(CLI::IsMember({"params", "artifact", "inputs"}));
  for (const auto& extra : spec.extra_options) {
    if (extra.is_flag)
      app.add_flag_callback(
          extra.flag, [&cl, flag = extra.flag] { cl.extra[flag] = {"true"}; }, extra.doc);
    else
      app.add_option(extra.flag, cl.extra[extra.flag], extra.doc)->type_name(extra.value_name);
  }
  // each parameter also as --KEY VALUE, the same as --set KEY=VALUE; not listed among the options
  // (the footer lists the parameters); an option of the same name, declared above, keeps it
  for (const auto& param : spec.params.specs()) {
    const std::string flag = "--" + param.key;
    if (app.get_option_no_throw(flag) != nullptr) continue;
    app.add_option_function<std::string>(
           flag, [&cl, key = param.key](const std::string& value) { cl.parameter_flags.push_back(key + "=" + value); })
        ->group("");
  }
}

/// NAME=PATH, or NAME[tag]=PATH for a gathered input (the tag may itself hold '=').
std::pair<std::string, std::string> split_input(const std::string& item) {
  const auto bracket = item.find('[');
  const auto eq = item.find('=');
  if (bracket != std::string::npos && bracket < eq) {
    const auto close = item.find("]=", bracket);
    if (close != std::string::npos) return {item.substr(0, close + 1), item.substr(close + 2)};
  }
  if (eq == std::string::npos) return {"", ""};
  return {item.substr(0, eq), item.substr(eq + 1)};
}

const InputSpec* find_input(const StageSpec& spec, const std::string& key) {
  const std::string base = key.substr(0, key.find('['));
  for (const auto& s : spec.inputs)
    if (s.name == base && (s.many || base == key)) return &s;
  return nullptr;
}

std::map<std::string, std::filesystem::path> resolve_inputs(const StageSpec& spec,
                                                            const std::vector<std::string>& ins) {
  std::map<std::string, std::filesystem::path> inputs;
  for (const auto& item : ins) {
    auto [key, path] = split_input(item);
    const InputSpec* s = key.empty() ? nullptr : find_input(spec, key);
    if (s == nullptr) {
      std::string names;
      for (const auto& known : spec.inputs)
        names += (names.empty() ? "" : ", ") + known.name + (known.many ? "[tag]" : "");
      throw InputError(InputProblem{"command line", "--in", "'" + item + "'", "NAME=PATH with NAME one of " + names});
    }
    if (s->many && key == s->name) {  // repeated plain NAME=PATH: tagged by its order
      const auto n = std::count_if(inputs.begin(), inputs.end(),
                                   [&](const auto& kv) { return kv.first.rfind(s->name + "[", 0) == 0; });
      key += "[" + std::to_string(n + 1) + "]";
    }
    if (inputs.count(key))
      throw InputError(InputProblem{"command line", "--in " + key,
                                    "twice ('" + inputs[key].string() + "', '" + path + "')", "each input once"});
    inputs[key] = path;
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);  // a symlink loop is ec, not a throw
    if (!std::filesystem::exists(status))
      throw InputError(InputProblem{path, "--in " + key, ec ? ec.message() : "no such file", "an existing artifact"});
    // A FIFO or a device would block the reader for ever; a directory is no artifact.
    if (!std::filesystem::is_regular_file(status))
      throw InputError(InputProblem{path, "--in " + key, "not a regular file", "an artifact file"});
  }
  for (const auto& s : spec.inputs) {
    const bool given = std::any_of(inputs.begin(), inputs.end(), [&](const auto& kv) {
      return kv.first == s.name || kv.first.rfind(s.name + "[", 0) == 0;
    });
    if (s.required && !given)
      throw InputError(
          InputProblem{"command line", "--in " + s.name, "nothing", "--in " + s.name + "=PATH (" + s.doc + ")"});
  }
  return inputs;
}

bool same_file(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a) && std::filesystem::exists(b)) return std::filesystem::equivalent(a, b, ec);
  return std::filesystem::absolute(a).lexically_normal() == std::filesystem::absolute(b).lexically_normal();
}

/// The output must be a new .h5 path: the stages write sidecars beside it under other extensions
/// (.xdmf, .csv), which must overwrite neither the artifact nor an input, nor may the artifact.
void check_output(const std::filesystem::path& out, const std::map<std::string, std::filesystem::path>& inputs) {
  if (out.extension() != ".h5")
    throw InputError(InputProblem{"command line", "--out", "'" + out.string() + "'",
                                  "a path ending in .h5 (sidecars are written beside it as .xdmf and .csv)"});
  if (std::filesystem::is_directory(out))
    throw InputError(InputProblem{"command line", "--out", "'" + out.string() + "', a directory", "a file path"});
  for (const auto& [name, in] : inputs)
    for (const char* extension : {".h5", ".xdmf", ".csv"})
      if (same_file(std::filesystem::path(out).replace_extension(extension), in))
        throw InputError(
            InputProblem{"command line", "--out", "'" + out.string() + "'",
                         "a path whose artifact and sidecars are not the input '" + name + "' (" + in.string() + ")"});
  probe_writable(out);  // a read-only tree fails now, not after the run
}

int run_body(const StageSpec& spec, CommandLine& cl, const StageBody& body) {
  init_logging(cl.quiet ? "warn" : cl.log_level);
  Params params(spec.params);
  if (!cl.config.empty()) params.apply_yaml(read_config(cl.config), cl.config);
  for (const auto& assignment : cl.parameter_flags) params.apply_assignment(assignment);
  for (const auto& assignment : cl.sets) params.apply_assignment(assignment);
  if (cl.print_params) {
    std::cout << params.to_yaml();
    return 0;
  }
  StageContext ctx(spec, std::move(params));
  ctx.inputs = resolve_inputs(spec, cl.ins);
  ctx.output = cl.out.empty() ? std::filesystem::path(spec.default_output) : std::filesystem::path(cl.out);
  if (spec.output != nullptr) check_output(ctx.output, ctx.inputs);
  ctx.threads = cl.threads > 0 ? cl.threads : omp_get_max_threads();
  omp_set_num_threads(ctx.threads);
  ctx.extra = cl.extra;
  body(ctx);
  return 0;
}

}  // namespace

std::string parameter_help(const ParamTable& table) {
  std::string text;
  for (const auto& spec : table.specs()) {
    const std::string unit = spec.unit.empty() ? "" : " [" + spec.unit + "]";
    std::string allowed;
    if (spec.type == ParamType::choice) {
      for (const auto& c : spec.choices) allowed += (allowed.empty() ? "one of " : ", ") + c;
    } else if (!spec.range.unbounded()) {
      allowed = spec.range.text();
    }
    text += fmt::format("  {:<24} {}{}, default {}{}\n      {}\n", spec.key, to_string(spec.type), unit,
                        value_text(spec.default_value), allowed.empty() ? "" : ", " + allowed, spec.doc);
  }
  return text;
}

StageContext::StageContext(const StageSpec& stage, Params resolved)
    : spec(stage), params(std::move(resolved)), clock_(stage.executable(), 0.0) {}

const std::filesystem::path& StageContext::input(const std::string& name) const {
  const auto it = inputs.find(name);
  if (it == inputs.end())
    throw InputError(InputProblem{"command line", "--in " + name, "nothing", "--in " + name + "=PATH"});
  return it->second;
}

std::vector<std::pair<std::string, std::filesystem::path>> StageContext::gathered(const std::string& name) const {
  std::vector<std::pair<std::string, std::filesystem::path>> out;
  const std::string prefix = name + "[";
  for (const auto& [key, path] : inputs)
    if (key.rfind(prefix, 0) == 0 && key.back() == ']')
      out.emplace_back(key.substr(prefix.size(), key.size() - prefix.size() - 1), path);
  return out;
}

std::string StageContext::run_fingerprint() const {
  std::string text = params.to_yaml();
  for (const auto& [name, hash] : input_hashes()) text += name + ": " + hash + "\n";
  return text;
}

const std::map<std::string, std::string>& StageContext::input_hashes() const {
  if (!input_hashes_) {
    input_hashes_.emplace();
    for (const auto& [name, path] : inputs) {
      const std::string declared = name.substr(0, name.find('['));  // a gathered one: NAME[tag]
      const auto spec_of = std::find_if(spec.inputs.begin(), spec.inputs.end(),
                                        [&](const InputSpec& in) { return in.name == declared; });
      const bool plain = spec_of != spec.inputs.end() && spec_of->plain_file;
      (*input_hashes_)[name] = plain ? sha256_file(path) : artifact::content_hash(path);
    }
  }
  return *input_hashes_;
}

artifact::CheckpointStamp StageContext::checkpoint_stamp() const { return {run_fingerprint(), provenance({})}; }

double StageContext::resume(const artifact::CheckpointStamp& stamp, const std::filesystem::path& checkpoint_file) {
  if (stamp.fingerprint != run_fingerprint())
    throw InputError(InputProblem{checkpoint_file.string(), "--resume", "a checkpoint of another run",
                                  "the same parameters and inputs (delete the checkpoint to start afresh)"});
  clock_.resume(stamp.provenance.wall_time_s, 0.0);
  return stamp.provenance.wall_time_s;
}

artifact::Provenance StageContext::provenance(std::vector<artifact::ErrorEstimate> estimates) const {
  artifact::Provenance p;
  p.producer = spec.executable();
  p.parameters_yaml = params.to_yaml();
  p.input_hashes = input_hashes();
  p.wall_time_s = elapsed_s();
  p.threads = threads;
  p.error_estimates = std::move(estimates);
  return p;
}

std::string inputs_json(const StageSpec& spec) {
  std::string out = "{\"stage\": " + json_quote(spec.executable()) + ", \"inputs\": [";
  for (std::size_t i = 0; i < spec.inputs.size(); ++i) {
    const InputSpec& in = spec.inputs[i];
    out +=
        fmt::format("{}\n  {{\"name\": {}, \"schema\": {}, \"required\": {}, \"gathered\": {}, \"description\": {}}}",
                    i ? "," : "", json_quote(in.name), json_quote(in.schema), in.required ? "true" : "false",
                    in.many ? "true" : "false", json_quote(in.doc));
  }
  return out + "\n]}\n";
}

int run_stage(int argc, char** argv, const StageSpec& spec, const StageBody& body) {
  CLI::App app{spec.summary, spec.executable()};
  app.footer(footer(spec));
  app.get_formatter()->column_width(34);
  CommandLine cl;
  add_options(app, cl, spec);
  if (const auto code = parse_or_exit(app, argc, argv, spec.executable())) return *code;
  if (cl.version) {
    // Line 1: the label people read; line 2: the code identity the runner keys its cache on.
    std::cout << spec.executable() << " " << version() << "\n"
              << "code " << code_identity(spec.code_files ? spec.code_files() : std::vector<std::filesystem::path>{})
              << "\n";
    return 0;
  }
  if (cl.emit_schema == "params") {
    std::cout << params_json_schema(spec.executable() + " parameters", spec.params);
    return 0;
  }
  if (cl.emit_schema == "inputs") {
    std::cout << inputs_json(spec);
    return 0;
  }
  if (cl.emit_schema == "artifact") {
    if (spec.output == nullptr) return std::cerr << spec.executable() << " writes no artifact\n", 2;
    std::cout << artifact::layout_to_json(*spec.output);
    return 0;
  }
  return run_guarded([&] { return run_body(spec, cl, body); });
}

}  // namespace tidepile::cli
