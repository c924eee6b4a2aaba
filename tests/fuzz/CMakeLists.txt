# Issue 29: a fixed-seed fuzz batch over every reader and parser (HDF5 artifacts by kind,
# checkpoints, stage and workflow YAML), through the real stages: each case must end in exit 0, or
# exit 2 with a message; never a crash, a hang or exit 1. Figures: docs/reliability.md.
# Under ASan (scripts/sanitize.sh) a case takes several times longer: a longer bound before a hang,
# and fewer cases (2000 had not finished after 34 min; every target still gets its seed and mutations).
if(TIDEPILE_SANITIZE)
  set(case_timeout_s 600)
  set(batch_timeout_s 7200)
  set(fuzz_cases 300)
else()
  set(case_timeout_s 60)
  set(batch_timeout_s 1200)
  set(fuzz_cases 2000)
endif()
add_test(NAME fuzz.readers-and-parsers
  COMMAND ${TIDEPILE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_stages.py --bin ${CMAKE_BINARY_DIR}/bin
          --source ${CMAKE_SOURCE_DIR} --cases ${fuzz_cases} --seed 1 --jobs 2 --timeout ${case_timeout_s})
set_tests_properties(fuzz.readers-and-parsers PROPERTIES LABELS "workflow;slow" TIMEOUT ${batch_timeout_s}
                     ENVIRONMENT "OMP_WAIT_POLICY=passive")

# Issue 29's sanitized subset in CI: every reader (each fuzz target's seed and two mutations) and
# the runner (every workflow's dry run, and a small real run) under valgrind's memcheck, on the
# ordinary build: an invalid read or write, a use of uninitialised memory or a definite leak is a
# finding. The whole suite under ASan and UBSan is scripts/sanitize.sh (too long for CI).
# Without valgrind (scripts/install-deps.sh --test installs it) the test fails and says so.
# Not in a sanitized build: valgrind cannot run ASan's executables.
if(TIDEPILE_SANITIZE)
  return()
endif()
find_program(TIDEPILE_VALGRIND valgrind)
if(TIDEPILE_VALGRIND)
  add_test(NAME sanitize.readers-and-runner-under-valgrind
    COMMAND ${TIDEPILE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_stages.py --bin ${CMAKE_BINARY_DIR}/bin
            --source ${CMAKE_SOURCE_DIR} --per-target 2 --seed 1 --jobs 2 --timeout 600
            "--wrapper=${TIDEPILE_VALGRIND} -q --error-exitcode=99 --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite")
else()
  add_test(NAME sanitize.readers-and-runner-under-valgrind
    COMMAND ${CMAKE_COMMAND} -E echo "valgrind is not installed: run scripts/install-deps.sh --test")
  set_tests_properties(sanitize.readers-and-runner-under-valgrind PROPERTIES WILL_FAIL TRUE)
endif()
set_tests_properties(sanitize.readers-and-runner-under-valgrind PROPERTIES LABELS "workflow;slow" TIMEOUT 1500
                     ENVIRONMENT "OMP_WAIT_POLICY=passive")
