#pragma once
// The engine's restart state (dem::RestartState) as datasets under one group of an artifact, so
// that every stage's checkpoint stores it the same way and resumes bit-identically.
#include <filesystem>
#include <string>
#include <vector>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/dem/simulation.hpp"

namespace tidepile::restart {

/// The datasets write_state writes under `group` (e.g. "/state"), for a checkpoint's layout.
std::vector<artifact::DatasetSpec> state_datasets(const std::string& group);

void write_state(artifact::Writer& w, const std::string& group, const dem::RestartState& state);
dem::RestartState read_state(const artifact::Reader& r, const std::string& group);

/// The stamp's dataset, for a checkpoint's layout.
artifact::DatasetSpec stamp_dataset();
/// Writes the stamp's fingerprint and commits the checkpoint with its provenance (last: the
/// writer's commit renames the file into place).
void commit_checkpoint(artifact::Writer& w, const artifact::CheckpointStamp& stamp);
artifact::CheckpointStamp read_stamp(const artifact::Reader& r);

/// The checkpoint path of an output: "<out>.checkpoint.h5".
std::filesystem::path checkpoint_path(const std::filesystem::path& output);

}  // namespace tidepile::restart
