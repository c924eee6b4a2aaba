#pragma once
#include "tidepile/artifact/layout.hpp"

namespace tidepile::local {
/// Layout of local.h5 ("tidepile.local", version 1): written by tidepile-local, read by
/// tidepile-avalanche and the report.
const artifact::Layout& local_layout();
}  // namespace tidepile::local
