#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/provenance.hpp"
#include "tidepile/cli/params.hpp"
#include "tidepile/core/progress.hpp"

namespace tidepile::cli {

/// An artifact a stage reads: given as --in NAME=PATH.
struct InputSpec {
  std::string name;    ///< e.g. "body"
  std::string schema;  ///< the artifact kind expected, e.g. "tidepile.body"
  std::string doc;
  bool required = true;
  /// Gathered (a workflow's {gather: STAGE}): any number of --in NAME[tag]=PATH (tag e.g.
  /// material=gravel) or repeated --in NAME=PATH; read them with StageContext::gathered.
  bool many = false;
  /// A plain file (a CSV table), not an artifact: its provenance hash is of its bytes.
  bool plain_file = false;
};

/// A stage-specific repeatable option beyond the conventions (e.g. tidepile-params' --check).
/// A flag (is_flag) does not change the result, so it is not a parameter: e.g. --resume.
struct ExtraOption {
  std::string flag;        ///< "--check"
  std::string value_name;  ///< "KEY=VALUE" (ignored for a flag)
  std::string doc;
  bool is_flag = false;  ///< present: extra[flag] = {"true"}
};

/// Everything the conventions need to know about one stage: its name, its parameter table
/// (the single declaration of its defaults), its inputs and its output artifact.
struct StageSpec {
  std::string name;  ///< "sandpile": the executable is tidepile-sandpile
  std::string summary;
  std::string description;
  ParamTable params;
  std::vector<InputSpec> inputs;
  const artifact::Layout* output = nullptr;  ///< nullptr: the stage writes a report, no artifact
  std::string default_output;                ///< e.g. "sandpile.h5"
  std::vector<ExtraOption> extra_options;
  /// Files the stage's results depend on that are not compiled into it (the report's script):
  /// part of its code identity (`--version`'s second line, what the runner keys the cache on).
  std::function<std::vector<std::filesystem::path>()> code_files = {};
  [[nodiscard]] std::string executable() const { return "tidepile-" + name; }
};

/// What a stage body receives once the command line is parsed and validated.
class StageContext {
 public:
  StageContext(const StageSpec& spec, Params params);
  const StageSpec& spec;
  Params params;
  std::map<std::string, std::filesystem::path> inputs;
  std::filesystem::path output;
  int threads = 1;
  std::map<std::string, std::vector<std::string>> extra;  ///< values of the extra options, by flag

  /// Path of a declared input (InputError if it was not given).
  [[nodiscard]] const std::filesystem::path& input(const std::string& name) const;
  /// The (tag, path) pairs of a gathered input, by tag (inputs keyed NAME[tag]).
  [[nodiscard]] std::vector<std::pair<std::string, std::filesystem::path>> gathered(const std::string& name) const;
  /// Provenance for the output: producer, version, resolved parameters, inputs' content
  /// hashes, wall time since the stage started, threads and the stage's error estimates.
  [[nodiscard]] artifact::Provenance provenance(std::vector<artifact::ErrorEstimate> estimates) const;
  [[nodiscard]] double elapsed_s() const { return clock_.elapsed_s(); }
  /// What identifies this run for its checkpoint: the resolved parameters and the inputs' content
  /// hashes (a --resume with anything else is refused).
  [[nodiscard]] std::string run_fingerprint() const;
  /// What this run's checkpoints carry: its fingerprint and its provenance so far.
  [[nodiscard]] artifact::CheckpointStamp checkpoint_stamp() const;
  /// Continues the run a checkpoint belongs to (--resume): refuses one of another run (InputError
  /// naming the file) and counts its earlier wall time in elapsed_s(); returns that time [s].
  double resume(const artifact::CheckpointStamp& stamp, const std::filesystem::path& checkpoint_file);

 private:
  /// The inputs' content hashes, computed once (checkpoints ask for them every few minutes).
  [[nodiscard]] const std::map<std::string, std::string>& input_hashes() const;
  Progress clock_;
  mutable std::optional<std::map<std::string, std::string>> input_hashes_;
};

using StageBody = std::function<void(StageContext&)>;

/// The stage's inputs as JSON (--emit-schema inputs): name, artifact schema, required, gathered;
/// what the runner checks a workflow's `inputs:` against before anything runs.
std::string inputs_json(const StageSpec& spec);

/// The stage conventions, in one place: --config, --set, --in, --out, --threads, --log-level,
/// --quiet, --version, --print-params, --emit-schema, --help listing every parameter with its
/// unit and default. Runs `body` and maps errors to exit codes (0 ok, 2 bad input, 1 internal).
int run_stage(int argc, char** argv, const StageSpec& spec, const StageBody& body);

/// The text --help prints after the options: every parameter with type, unit, default, range, doc.
std::string parameter_help(const ParamTable& table);

}  // namespace tidepile::cli
