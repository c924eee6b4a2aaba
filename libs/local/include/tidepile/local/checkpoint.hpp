#pragma once
#include <filesystem>
#include <string>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/provenance.hpp"
#include "tidepile/dem/simulation.hpp"
#include "tidepile/local/local_run.hpp"

namespace tidepile::local {

/// An exact checkpoint: the engine's restart state, what was recorded so far, and the stamp
/// (fingerprint and provenance so far) of the run it belongs to.
struct Checkpoint {
  dem::RestartState state;
  Record record;
  artifact::CheckpointStamp stamp;
};

const artifact::Layout& checkpoint_layout();

/// Written atomically (temporary name, then rename), so a kill during the write keeps the previous one.
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
Checkpoint read_checkpoint(const std::filesystem::path& path);

}  // namespace tidepile::local
