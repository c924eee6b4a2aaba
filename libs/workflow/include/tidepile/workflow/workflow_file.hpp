#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace tidepile::workflow {

/// Where a stage input comes from: another stage's output, or a file.
struct InputRef {
  std::string stage;           ///< upstream stage name (empty for a file)
  std::filesystem::path file;  ///< absolute path of a file input (empty for a stage)
  /// {gather: STAGE}: every instance of the stage that agrees with this one on their common axes,
  /// passed as --in NAME[axis=value,...]=PATH each (Snakemake's expand, a campaign's fan-in).
  bool gather = false;
  [[nodiscard]] bool is_file() const { return stage.empty(); }
};

/// What a batch job of a stage asks the cluster for beyond its threads (--executor slurm); none of
/// it changes a result, so none of it is in a cache key. The local executor ignores it.
struct BatchResources {
  double memory_mb = 0;     ///< --mem (0: the cluster's default)
  double time_limit_s = 0;  ///< --time (0: the partition's limit)
  /// Times a stage that Slurm stopped at its time limit is submitted again from its checkpoint
  /// (a resumable stage that wrote one); 0: it fails.
  int resubmits = 0;
};

/// One stage as written in the workflow file, before matrix expansion.
struct StageDecl {
  std::string name;
  std::string run;  ///< executable tidepile-<run>
  /// Parameter block in file order: key -> value text (a YAML scalar, or a flow list "[a, b]"),
  /// possibly holding ${axis} placeholders.
  std::vector<std::pair<std::string, std::string>> params;
  std::map<std::string, InputRef> inputs;
  std::vector<std::string> over;  ///< axes varied explicitly (beyond those its parameters and inputs use)
  int threads = 0;                ///< 0: the runner divides its threads among parallel jobs
  BatchResources batch;
  int line = 0;  ///< line of the stage in the file, for messages
};

struct Axis {
  std::string name;
  std::vector<std::string> values;
};

/// `lookup:` NAME: {by: AXIS, values: {VALUE: TEXT, ...}}: ${NAME} is TEXT for the axis's VALUE, so a
/// setting that belongs to a matrix value (a material's quiescence level) is written once, beside
/// the others, and a stage that uses it varies along AXIS (GitHub Actions' matrix `include`, reduced
/// to one axis per name).
struct Lookup {
  std::string name;
  std::string by;
  std::map<std::string, std::string> values;
};

struct Workflow {
  std::string source;  ///< file path, or "<embedded default>"
  std::string name;    ///< file stem: names the run's manifest and link tree
  std::string description;
  std::filesystem::path store;  ///< content-addressed store: `store:` beside the file, else ./.tidepile
  std::vector<Axis> matrix;
  std::vector<Lookup> lookups;
  std::vector<StageDecl> stages;
  [[nodiscard]] const StageDecl* find(const std::string& stage) const;
  [[nodiscard]] const Lookup* find_lookup(const std::string& lookup) const;
  /// `binding` (axis -> value) with every lookup whose axis it binds added (name -> text).
  [[nodiscard]] std::map<std::string, std::string> with_lookups(std::map<std::string, std::string> binding) const;
};

/// Parses and validates a workflow (format: schemas/workflow.schema.json). Every error is an
/// InputError naming `source`, the line and the key. Relative file inputs and a `store:` are
/// resolved against `base_dir`.
Workflow parse_workflow(const std::string& yaml_text, const std::string& source, const std::string& name,
                        const std::filesystem::path& base_dir);
Workflow load_workflow(const std::filesystem::path& file);

/// Keeps only some values of one matrix axis, "AXIS=VALUE[,VALUE...]" (`tidepile run --only`: a
/// campaign's shard). The instances keep their cache keys, so the shards of a campaign fill the store
/// that the whole campaign reads; the workflow's name gains ".AXIS-VALUE-..." so that each shard's
/// run keeps its own manifest and campaign table. An unknown axis or value is an InputError.
void restrict_matrix(Workflow& wf, const std::string& restriction);

/// The ${axis} names a text refers to, in order of appearance.
std::vector<std::string> placeholders(const std::string& text);
/// Replaces each ${axis} by its value in `binding`.
std::string substitute(const std::string& text, const std::map<std::string, std::string>& binding);

}  // namespace tidepile::workflow
