tidepile_add_library(workflow
  SOURCES src/workflow_file.cpp src/graph.cpp src/store.cpp src/executor.cpp src/slurm_executor.cpp src/runner.cpp
          src/run_progress.cpp src/run_index.cpp
  DEPS tidepile::core tidepile::artifact)
target_link_libraries(tidepile_workflow PRIVATE yaml-cpp)
