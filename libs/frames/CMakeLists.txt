# libs/frames: SPEC §2 — the LOC frame, the terms of the equation of motion in the rotating
# frame, F_E and its slope angles, and the asteroid's own gravity two ways.
tidepile_add_library(frames
  SOURCES src/local_frame.cpp src/forcing.cpp src/gravity.cpp
  DEPS tidepile::core)
