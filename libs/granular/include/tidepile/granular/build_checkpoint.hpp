#pragma once
// The sandpile build's exact checkpoint file (tidepile-sandpile --resume).
#include <filesystem>
#include <string>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/provenance.hpp"
#include "tidepile/granular/sandpile.hpp"

namespace tidepile::granular {

const artifact::Layout& build_checkpoint_layout();

/// Written atomically (temporary name, then rename): a kill during the write keeps the previous one.
void write_build_checkpoint(const std::filesystem::path& path, const BuildCheckpoint& checkpoint,
                            const artifact::CheckpointStamp& stamp);

/// The checkpoint, and the stamp (fingerprint, provenance so far) of the run it belongs to.
std::pair<BuildCheckpoint, artifact::CheckpointStamp> read_build_checkpoint(const std::filesystem::path& path);

}  // namespace tidepile::granular
