# libs/restart: the engine's exact restart state as datasets of an artifact, shared by the stages'
# checkpoints (tidepile-local, tidepile-sandpile --resume).
tidepile_add_library(restart
  SOURCES src/restart_state.cpp
  DEPS tidepile::core tidepile::dem tidepile::artifact)
