# The report draws with Debian's python3 (python3-matplotlib, python3-h5py): prefer /usr/bin/python3
# over other interpreters on PATH that may lack them. TIDEPILE_PYTHON / TIDEPILE_REPORT_SCRIPT in
# the environment override the interpreter and the script at run time (--help says so).
find_program(TIDEPILE_PYTHON_EXECUTABLE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TIDEPILE_PYTHON_EXECUTABLE)
  find_program(TIDEPILE_PYTHON_EXECUTABLE NAMES python3 REQUIRED)
endif()
tidepile_add_app(report SOURCES main.cpp DEPS tidepile::cli tidepile::body tidepile::frames tidepile::local
  tidepile::avalanche tidepile::granular tidepile::reshape tidepile::workflow tidepile::campaign)
target_compile_definitions(tidepile-report PRIVATE TIDEPILE_PYTHON="${TIDEPILE_PYTHON_EXECUTABLE}")
# The drawing script lies at ../share/tidepile/report/ from the executable, in the build tree (a
# copy, refreshed when the script changes) as in an installed tree, so that the stage runs anywhere.
# The script imports scripts/sandpile_side_view.py from its parent directory: share/tidepile/
# mirrors scripts/ for both.
set(report_scripts report/tidepile_report.py report/report_index.py sandpile_side_view.py)
set(report_script_copies)
foreach(script IN LISTS report_scripts)
  set(copy ${CMAKE_BINARY_DIR}/share/tidepile/${script})
  add_custom_command(OUTPUT ${copy} COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/scripts/${script} ${copy}
    DEPENDS ${CMAKE_SOURCE_DIR}/scripts/${script} COMMENT "Copying scripts/${script} beside bin/")
  list(APPEND report_script_copies ${copy})
  get_filename_component(subdir ${script} DIRECTORY)
  install(FILES ${CMAKE_SOURCE_DIR}/scripts/${script} DESTINATION share/tidepile/${subdir})
endforeach()
add_custom_target(tidepile-report-script ALL DEPENDS ${report_script_copies})
add_dependencies(tidepile-report tidepile-report-script)
tidepile_stage_schemas(report ARTIFACT)
