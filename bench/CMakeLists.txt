# Benchmarks print their stage's own unit (particle-steps/s, ...) for 1 and 2 threads.
add_executable(tidepile-bench-dem dem_bench.cpp)
target_link_libraries(tidepile-bench-dem PRIVATE tidepile::dem tidepile_flags)
target_compile_definitions(tidepile-bench-dem PRIVATE TIDEPILE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# The time-step study of docs/numerics.md (error against dt and run time, observed orders).
add_executable(tidepile-study-dem-dt dem_dt_study.cpp)
target_link_libraries(tidepile-study-dem-dt PRIVATE tidepile::dem tidepile_flags)
