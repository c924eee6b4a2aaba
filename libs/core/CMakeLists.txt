tidepile_version_source(${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
tidepile_add_library(core
  SOURCES src/error.cpp src/hash.cpp src/json.cpp src/carlson.cpp src/process.cpp src/text_file.cpp src/progress.cpp src/log.cpp src/code_identity.cpp src/closest.cpp src/machine.cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  DEPS Eigen3::Eigen spdlog::spdlog OpenSSL::Crypto)
add_dependencies(tidepile_core tidepile_version)
