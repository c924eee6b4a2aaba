#pragma once
#include <filesystem>
#include <string>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/dem/simulation.hpp"
#include "tidepile/local/local_run.hpp"

namespace tidepile::local {

/// An exact checkpoint: the engine's restart state, what was recorded so far, and the fingerprint
/// (resolved parameters and inputs' hashes) of the run it belongs to.
struct Checkpoint {
  dem::RestartState state;
  Record record;
  std::string fingerprint;
};

const artifact::Layout& checkpoint_layout();

/// Written atomically (temporary name, then rename), so a kill during the write keeps the previous one.
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
Checkpoint read_checkpoint(const std::filesystem::path& path);

}  // namespace tidepile::local
