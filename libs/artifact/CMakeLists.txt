tidepile_add_library(artifact
  SOURCES src/h5.cpp src/layout.cpp src/writer.cpp src/reader.cpp src/content_hash.cpp src/seal.cpp src/xdmf.cpp src/yaml_keys.cpp
  DEPS tidepile::core Eigen3::Eigen)
target_link_libraries(tidepile_artifact PRIVATE HDF5::HDF5)
target_link_libraries(tidepile_artifact PUBLIC yaml-cpp)  # yaml_keys.hpp includes it
