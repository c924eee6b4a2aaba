tidepile_add_library(cli
  SOURCES src/params.cpp src/stage.cpp
  DEPS tidepile::core tidepile::artifact)
target_link_libraries(tidepile_cli PRIVATE CLI11::CLI11 yaml-cpp OpenMP::OpenMP_CXX)
