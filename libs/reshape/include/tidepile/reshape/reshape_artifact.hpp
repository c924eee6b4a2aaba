#pragma once
#include "tidepile/artifact/layout.hpp"

namespace tidepile::reshape {
/// Layout of reshape.h5 ("tidepile.reshape", version 1): written by tidepile-reshape; its
/// /summary/* scalars are what the runner's campaign.csv concatenates.
const artifact::Layout& reshape_layout();
}  // namespace tidepile::reshape
