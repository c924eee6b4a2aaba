# Thin executables: parse arguments, call a library, write an artifact.
add_subdirectory(params)
add_subdirectory(rubblepile)
add_subdirectory(flyby)
add_subdirectory(tidepile)
add_subdirectory(forcing)
add_subdirectory(sandpile)
add_subdirectory(report)
add_subdirectory(local)
