# libs/granular: grain-size distribution, rough floor, funnel pour, settling, pile metrics and the
# sandpile.h5 layout (issue 4; docs/sandpile.md).
tidepile_add_library(granular
  SOURCES src/radius_distribution.cpp src/rough_floor.cpp src/sandpile.cpp src/pile_metrics.cpp src/layout.cpp src/build_checkpoint.cpp
  DEPS tidepile::core tidepile::dem tidepile::artifact tidepile::restart Eigen3::Eigen)
target_link_libraries(tidepile_granular PRIVATE spdlog::spdlog yaml-cpp)
