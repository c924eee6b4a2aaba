#pragma once
#include "tidepile/artifact/layout.hpp"
#include "tidepile/artifact/reader.hpp"
#include "tidepile/dem/simulation.hpp"

namespace tidepile::granular {

/// Layout of sandpile.h5 (schema "tidepile.sandpile"), the single description its writer,
/// its readers (tidepile-local) and schemas/artifacts/sandpile.json use.
const artifact::Layout& sandpile_layout();

/// The settled pile's pair contacts (/contacts: stable ids, tangential and rolling springs) as a
/// dem::RestartState for Simulation::seed_pair_history; empty when the file has none.
dem::RestartState pile_contacts(const artifact::Reader& sandpile);

/// True when the pile's rigid floor spheres are of the ground material (/material/ground), false
/// when of the pile's own: /material/floor, or for piles written before it the build's
/// floor_material parameter (provenance). InputError when the file says neither.
bool floor_of_ground_material(const artifact::Reader& sandpile);

}  // namespace tidepile::granular
