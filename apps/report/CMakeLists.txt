# The report draws with Debian's python3 (python3-matplotlib, python3-h5py): prefer /usr/bin/python3
# over other interpreters on PATH that may lack them. TIDEPILE_PYTHON / TIDEPILE_REPORT_SCRIPT in
# the environment override both at run time.
find_program(TIDEPILE_PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TIDEPILE_PYTHON_EXECUTABLE)
  find_program(TIDEPILE_PYTHON_EXECUTABLE NAMES python3 REQUIRED)
endif()
tidepile_add_app(report SOURCES main.cpp DEPS tidepile::cli tidepile::body tidepile::frames tidepile::local
  tidepile::avalanche tidepile::granular tidepile::reshape tidepile::workflow)
target_compile_definitions(tidepile-report PRIVATE TIDEPILE_PYTHON="${TIDEPILE_PYTHON_EXECUTABLE}"
  TIDEPILE_REPORT_SCRIPT="${CMAKE_SOURCE_DIR}/scripts/report/tidepile_report.py")
tidepile_stage_schemas(report ARTIFACT)
