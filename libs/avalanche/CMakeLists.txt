# libs/avalanche: the avalanche analysis of a local run (paper §3.3-3.4; docs/avalanche.md) —
# kinetic-energy events, displaced grains, depth below the surface, pile shape, classification and
# the paper's Eq. 8 safety check, the avalanche.h5 layout (issue 7). Pure functions: the stage reads and writes.
tidepile_add_library(avalanche
  SOURCES src/events.cpp src/motion.cpp src/shape.cpp src/analysis.cpp src/layout.cpp src/safety.cpp
  DEPS tidepile::core tidepile::granular tidepile::frames tidepile::artifact Eigen3::Eigen)
