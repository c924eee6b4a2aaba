#pragma once
#include "tidepile/artifact/layout.hpp"

namespace tidepile::granular {

/// Layout of sandpile.h5 (schema "tidepile.sandpile"), the single description its writer,
/// its readers (tidepile-local) and schemas/artifacts/sandpile.json use.
const artifact::Layout& sandpile_layout();

}  // namespace tidepile::granular
