#pragma once
#include <vector>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/artifact/writer.hpp"
#include "tidepile/local/quiet_start.hpp"

namespace tidepile::local {
/// Layout of local.h5 ("tidepile.local", version 1): written by tidepile-local, read by
/// tidepile-avalanche and the report.
const artifact::Layout& local_layout();

/// The optional datasets of a quiet start another run can take over (QuietStartState and its
/// QuietStartOutcome), in local.h5 and in the local stage's checkpoint.
std::vector<artifact::DatasetSpec> quiet_start_datasets();
/// A QuietStartOutcome as the four numbers both files store: time (s), kinetic energy (J), steps,
/// grain-steps integrated.
Eigen::Vector4d outcome_vector(const QuietStartOutcome& q);
QuietStartOutcome outcome_from(const Eigen::VectorXd& v);
void write_quiet_start(artifact::Writer& w, const QuietStartOutcome& outcome, const QuietStartState& kept);
/// InputError naming the file when `r` holds no quiet start.
std::pair<QuietStartOutcome, QuietStartState> read_quiet_start(const artifact::Reader& r);
[[nodiscard]] bool has_quiet_start(const artifact::Reader& r);
}  // namespace tidepile::local
