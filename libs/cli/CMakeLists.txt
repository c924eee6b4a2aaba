tidepile_add_library(cli
  SOURCES src/params.cpp src/stage.cpp src/command_line.cpp
  DEPS tidepile::core tidepile::artifact)
target_link_libraries(tidepile_cli PUBLIC CLI11::CLI11 PRIVATE yaml-cpp OpenMP::OpenMP_CXX)
