# libs/local: the local simulation (paper §3.3) — window, output schedule, driver, checkpoints,
# the local.h5 layout (issue 7).
tidepile_add_library(local
  SOURCES src/local_run.cpp src/checkpoint.cpp src/local_artifact.cpp src/quiet_start.cpp src/quiescence.cpp
  DEPS tidepile::core tidepile::dem tidepile::frames tidepile::artifact tidepile::restart)
