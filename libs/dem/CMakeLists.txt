tidepile_add_library(dem
  SOURCES src/material.cpp src/contact_params.cpp src/timestep.cpp
  DEPS tidepile::core OpenMP::OpenMP_CXX)
