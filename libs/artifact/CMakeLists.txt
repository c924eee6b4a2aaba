tidepile_add_library(artifact
  SOURCES src/h5.cpp src/layout.cpp src/writer.cpp src/reader.cpp src/content_hash.cpp src/xdmf.cpp
  DEPS tidepile::core Eigen3::Eigen)
target_link_libraries(tidepile_artifact PRIVATE HDF5::HDF5 yaml-cpp)
