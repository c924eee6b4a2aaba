# Issue 29: a fixed-seed fuzz batch over every reader and parser (HDF5 artifacts by kind,
# checkpoints, stage and workflow YAML), through the real stages: each case must end in exit 0, or
# exit 2 with a message; never a crash, a hang or exit 1. Figures: docs/reliability.md.
add_test(NAME fuzz.readers-and-parsers
  COMMAND ${TIDEPILE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_stages.py --bin ${CMAKE_BINARY_DIR}/bin
          --source ${CMAKE_SOURCE_DIR} --cases 2000 --seed 1 --jobs 2)
set_tests_properties(fuzz.readers-and-parsers PROPERTIES LABELS "workflow;slow" TIMEOUT 1200
                     ENVIRONMENT "OMP_WAIT_POLICY=passive")
