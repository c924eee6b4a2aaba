configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
tidepile_add_library(core
  SOURCES src/error.cpp src/hash.cpp src/json.cpp src/carlson.cpp src/process.cpp src/text_file.cpp src/progress.cpp src/log.cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  DEPS Eigen3::Eigen spdlog::spdlog OpenSSL::Crypto)
