#pragma once
#include "tidepile/artifact/layout.hpp"

namespace tidepile::frames {

/// Layout of forcing.h5 ("tidepile.forcing", version 1): written by tidepile-forcing, read by
/// tidepile-local and the report. Per-site groups /sites/<key>/; pole summaries /summary/<p_x|p_y|p_z>/.
const artifact::Layout& forcing_layout();

}  // namespace tidepile::frames
