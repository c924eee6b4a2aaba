# libs/frames: SPEC §2 — the LOC frame, the terms of the equation of motion in the rotating
# frame, F_E and its slope angles, the asteroid's own gravity two ways, surface sites, the
# per-site forcing series and the surface map of slope change (the forcing stage's physics).
tidepile_add_library(frames
  SOURCES src/local_frame.cpp src/forcing.cpp src/gravity.cpp src/interpolation.cpp src/sites.cpp
          src/site_forcing.cpp src/surface_map.cpp src/forcing_artifact.cpp src/local_frame_force.cpp
  DEPS tidepile::core tidepile::artifact tidepile::dem OpenMP::OpenMP_CXX)
