#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tidepile::workflow {

/// What the store keeps about one entry beside its output (meta.yaml).
struct EntryMeta {
  std::string key;
  std::string executable;
  std::string version;                              ///< the stage's label, for people
  std::string code;                                 ///< its code identity: what the key holds (StageTool::code)
  std::string params_yaml;                          ///< canonical, from the executable itself
  std::map<std::string, std::string> input_hashes;  ///< input name -> content hash
  std::string output_hash;                          ///< content hash of the output ("" if none)
  std::string output_file = "output.h5";            ///< what was hashed: output.h5, or stdout.txt (no artifact)
  double wall_time_s = 0;
  std::string label;  ///< the instance that produced it first, for humans
};

/// Cache key of a stage run: SHA-256 over the executable's name, its code identity (not its
/// version label: a commit to the docs keeps every entry), its canonical parameters and the
/// content hash of each input (DVC's run-cache, Bazel's action key).
std::string cache_key(const EntryMeta& ingredients);

/// Content-addressed store of stage outputs: <root>/objects/<k0k1>/<key>/ holds output.h5 (and
/// whatever else the stage wrote), log.txt and meta.yaml. Entries appear by an atomic rename of
/// a finished work directory, so a killed run never leaves a half entry; per-key file locks keep
/// two runners from building the same entry at once.
class Store {
 public:
  explicit Store(std::filesystem::path root);
  [[nodiscard]] const std::filesystem::path& root() const { return root_; }
  [[nodiscard]] std::filesystem::path entry(const std::string& key) const;
  [[nodiscard]] bool has(const std::string& key) const;
  /// nullopt when the entry has no meta.yaml or one that does not parse.
  [[nodiscard]] std::optional<EntryMeta> meta(const std::string& key) const;
  /// Why the entry cannot be used as it is, "" when it can: its meta.yaml unreadable, its output
  /// (output.h5, or stdout.txt for a stage without an artifact) missing, or its content no longer
  /// the hash recorded when it was published (an edited or truncated file).
  [[nodiscard]] std::string broken(const std::string& key) const;
  /// A fresh private directory to run a stage in.
  [[nodiscard]] std::filesystem::path make_workdir(const std::string& key) const;
  /// The one directory a resumable stage runs its key in: kept when the run is interrupted or the
  /// stage is killed, so that the next run continues from the checkpoint the stage left there.
  [[nodiscard]] std::filesystem::path resume_dir(const std::string& key) const;
  /// Readies resume_dir(key) for a run (hold the key's lock): of what an earlier run left, only the
  /// checkpoints (*.checkpoint.h5) and the logs stay (log.txt becomes log.segment-<n>.txt); `fresh`
  /// (--force) clears those too.
  [[nodiscard]] std::filesystem::path prepare_resume_dir(const std::string& key, bool fresh) const;
  /// Whether a work directory holds a checkpoint to continue from.
  [[nodiscard]] static bool holds_checkpoint(const std::filesystem::path& workdir);
  /// The keys of the resume directories present.
  [[nodiscard]] std::vector<std::string> resume_keys() const;
  /// Writes meta.yaml into `workdir` and renames it into place (replacing an existing entry).
  void publish(const std::filesystem::path& workdir, const EntryMeta& meta) const;
  void remove(const std::string& key) const;
  [[nodiscard]] std::vector<std::string> keys() const;

  /// An exclusive lock on one key (flock: released by the kernel if the holder dies).
  class Lock {
   public:
    Lock() = default;
    explicit Lock(int fd) : fd_(fd) {}
    Lock(Lock&& other) noexcept;
    Lock& operator=(Lock&& other) noexcept;
    Lock(const Lock&) = delete;
    Lock& operator=(const Lock&) = delete;
    ~Lock();
    [[nodiscard]] bool held() const { return fd_ >= 0; }

   private:
    int fd_ = -1;
  };
  /// Non-blocking: an unheld Lock when another process holds the key.
  [[nodiscard]] Lock try_lock(const std::string& key) const;

  /// What a runner holds for as long as it runs: locks/run-PID.lease, flock'ed, holding its start
  /// time. gc keeps every entry a live run may use (published or used since the oldest live start).
  [[nodiscard]] Lock take_run_lease() const;
  /// The start times (seconds since the epoch) of the runs that hold a lease now; stale leases of
  /// dead runs are removed.
  [[nodiscard]] std::vector<double> live_run_starts() const;
  /// Marks an entry used now (its meta.yaml's time), so that gc sees a live run's use of it.
  void touch(const std::string& key) const;
  /// When the entry was published or last touched (seconds since the epoch; 0 if unknown).
  [[nodiscard]] double last_used(const std::string& key) const;

 private:
  std::filesystem::path root_;
};

std::string meta_to_yaml(const EntryMeta& meta);
EntryMeta meta_from_yaml(const std::string& yaml_text);

}  // namespace tidepile::workflow
