# libs/reshape: the flexible rubble pile through the encounter (paper §3.1, issue 10) — planet tide
# along the flyby's Kepler orbit, shape factor and spin diagnostics, preparation and encounter
# drivers over dem::Simulation with dem::SelfGravity, the reshape.h5 layout.
tidepile_add_library(reshape
  SOURCES src/tide.cpp src/diagnostics.cpp src/reshape_run.cpp src/reshape_artifact.cpp src/rigid_companion.cpp
  DEPS tidepile::core tidepile::dem tidepile::body tidepile::artifact)
