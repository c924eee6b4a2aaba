# libs/body: ellipsoid geometry, rubble-pile packing, mass properties, Kepler orbit, rigid-body
# dynamics, the DOP853 integrator and the flyby driver; the body.h5/flyby.h5 layouts (issue 5).
tidepile_add_library(body
  SOURCES src/ellipsoid.cpp src/packing.cpp src/mass_properties.cpp src/kepler.cpp src/rigid_body.cpp
          src/dop853.cpp src/flyby.cpp src/layouts.cpp
  DEPS tidepile::core tidepile::artifact Eigen3::Eigen)
target_link_libraries(tidepile_body PRIVATE spdlog::spdlog)
