add_executable(tidepile-teststage teststage.cpp)
target_link_libraries(tidepile-teststage PRIVATE tidepile::cli tidepile::artifact tidepile::restart tidepile_flags)

tidepile_add_test(test_workflow_graph LABELS unit workflow SOURCES test_graph.cpp test_run_progress.cpp
                  DEPS tidepile::workflow)
tidepile_add_test(test_workflow_runner LABELS workflow SOURCES test_runner.cpp DEPS tidepile::workflow tidepile::artifact)
add_dependencies(test_workflow_runner tidepile tidepile-teststage tidepile-params tidepile-codestage tidepile-avalanche)

# Issue 29, item 4: tidepile-codestage is the test stage linked with one more library, whose source
# lives in the build tree, so that Runner.ALibraryEditRerunsExactlyTheStagesBuiltFromIt can edit it
# and rebuild (no other test uses either).
set(codelib_source ${CMAKE_CURRENT_BINARY_DIR}/codelib.cpp)
if(NOT EXISTS ${codelib_source})
  file(WRITE ${codelib_source} "double codelib_offset() { return 0.0; }\n")
endif()
add_library(tidepile_codelib STATIC ${codelib_source})
target_link_libraries(tidepile_codelib PRIVATE tidepile_flags)
add_executable(tidepile-codestage teststage.cpp)
target_compile_definitions(tidepile-codestage PRIVATE TIDEPILE_TESTSTAGE_CODELIB)
target_link_libraries(tidepile-codestage PRIVATE tidepile::cli tidepile::artifact tidepile::restart tidepile_codelib
                                                 tidepile_flags)
target_compile_definitions(test_workflow_runner PRIVATE TIDEPILE_CODELIB_SOURCE="${codelib_source}"
  TIDEPILE_CMAKE_COMMAND="${CMAKE_COMMAND}" TIDEPILE_BUILD_DIR="${CMAKE_BINARY_DIR}"
  TIDEPILE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Issue 29: kill -9 the runner and its stages at 50 random points of a small campaign, with gc and
# a second runner interleaved; the store must come out valid and give the undisturbed hashes.
add_test(NAME store.torture COMMAND ${TIDEPILE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/store_torture.py
                                    ${CMAKE_BINARY_DIR}/bin --kills 50 --seed 1)
set_tests_properties(store.torture PROPERTIES LABELS "workflow;slow" TIMEOUT 600)

# Issue 33: the Slurm executor against a real one-node cluster (munged, slurmctld, slurmd of
# Debian's packages), started once for these tests and stopped after them, under the build tree;
# they share it one at a time (RESOURCE_LOCK) while the rest of the suite runs beside them.
if(TIDEPILE_SLURM_TESTS)
  set(slurm_dir ${CMAKE_BINARY_DIR}/slurm-cluster)
  # its own ports, away from the script's default (a user's trial cluster) and Slurm's (6817); 8 CPUs
  # on a smaller machine, for the trivial jobs of the array test that mostly wait on Slurm
  set(slurm_env "TIDEPILE_SLURM_DIR=${slurm_dir};TIDEPILE_SLURM_PORT=6937;TIDEPILE_SLURM_CPUS=8")
  add_test(NAME slurm.cluster-start COMMAND ${CMAKE_SOURCE_DIR}/scripts/slurm-local-cluster.sh start)
  add_test(NAME slurm.cluster-stop COMMAND ${CMAKE_SOURCE_DIR}/scripts/slurm-local-cluster.sh stop)
  set_tests_properties(slurm.cluster-start PROPERTIES FIXTURES_SETUP slurm_cluster LABELS slurm
                       ENVIRONMENT "${slurm_env}")
  set_tests_properties(slurm.cluster-stop PROPERTIES FIXTURES_CLEANUP slurm_cluster LABELS slurm
                       ENVIRONMENT "${slurm_env}")
  tidepile_add_test(test_workflow_slurm LABELS slurm SOURCES test_slurm_cluster.cpp
                    DEPS tidepile::workflow tidepile::artifact
                    PROPERTIES FIXTURES_REQUIRED slurm_cluster RESOURCE_LOCK slurm_cluster TIMEOUT 1500)
  add_dependencies(test_workflow_slurm tidepile tidepile-teststage)
  target_compile_definitions(test_workflow_slurm PRIVATE TIDEPILE_SLURM_DIR="${slurm_dir}")
endif()
