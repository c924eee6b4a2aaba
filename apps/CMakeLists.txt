# Thin executables: parse arguments, call a library, write an artifact.
add_subdirectory(params)
add_subdirectory(rubblepile)
add_subdirectory(flyby)
add_subdirectory(tidepile)
add_subdirectory(forcing)
add_subdirectory(sandpile)
add_subdirectory(report)
add_subdirectory(local)
add_subdirectory(avalanche)
add_subdirectory(reshape)
add_subdirectory(campaign-stats)

# What `tidepile run` needs and nothing else (the runner and every stage): README command 1 builds
# this target only; the tests and benchmarks are built by command 2 (scripts/setup.sh --ci).
get_property(stage_targets GLOBAL PROPERTY TIDEPILE_STAGE_TARGETS)
add_custom_target(tidepile-stages)
add_dependencies(tidepile-stages tidepile ${stage_targets})
