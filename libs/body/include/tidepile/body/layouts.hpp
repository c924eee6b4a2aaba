#pragma once
// The artifact layouts of the body model (body.h5) and the rigid flyby (flyby.h5): the single
// description their writers (tidepile-rubblepile, tidepile-flyby), their readers (the flyby and
// forcing stages) and the schemas in schemas/artifacts/ use.
#include "tidepile/artifact/layout.hpp"

namespace tidepile::body {

const artifact::Layout& body_layout();   ///< "tidepile.body", version 1
const artifact::Layout& flyby_layout();  ///< "tidepile.flyby", version 1

}  // namespace tidepile::body
