#pragma once
#include <map>
#include <string>
#include <vector>

namespace tidepile::artifact {

/// An error estimate a stage computed: what it is, its value, its unit.
struct ErrorEstimate {
  std::string name;  ///< HDF5-safe identifier, e.g. "energy_balance_relative"
  double value = 0;
  std::string unit;
  std::string description;
};

/// What produced an artifact (SPEC §1): stored as attributes of the root group.
struct Provenance {
  std::string producer;                             ///< executable, e.g. "tidepile-sandpile"
  std::string producer_version;                     ///< empty: this build's tidepile::version()
  std::string parameters_yaml;                      ///< the full resolved parameters
  std::map<std::string, std::string> input_hashes;  ///< input name -> content hash (sha256 hex)
  double wall_time_s = 0;
  int threads = 1;
  std::vector<ErrorEstimate> error_estimates;
};

/// What a checkpoint carries besides the state: the fingerprint of its run (resolved parameters
/// and inputs' hashes, which a resume must match) and the run's provenance so far, whose wall time
/// a resumed run adds to its own so that the artifact reports the whole run's cost.
struct CheckpointStamp {
  std::string fingerprint;
  Provenance provenance;
};

/// Root attributes that describe the run rather than the result; they are excluded from
/// the content hash so that the same result has the same hash for any thread count or speed.
inline const std::vector<std::string>& volatile_attributes() {
  static const std::vector<std::string> names = {"wall_time_s", "threads"};
  return names;
}

}  // namespace tidepile::artifact
