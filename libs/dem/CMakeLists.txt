tidepile_add_library(dem
  SOURCES src/material.cpp src/contact_params.cpp src/timestep.cpp src/contact_model.cpp src/particles.cpp src/walls.cpp src/analytic_cases.cpp src/thread_governor.cpp
          src/grain_sleep.cpp src/free_spin.cpp
          src/force_terms.cpp src/neighbours.cpp src/contact_pass.cpp src/simulation.cpp
          src/self_gravity.cpp
  DEPS tidepile::core OpenMP::OpenMP_CXX)
# The library's rounding, one interface target, so that code compiled with its private kernels
# (the lane tests, tests/dem) takes the same flags: bit-identical results for any thread count need
# the same rounding in every inlined copy of the contact kernel, so the compiler may not fuse a*b+c
# differently in different places (-ffp-contract=off); sqrt without the errno branch, since the
# kernel never takes roots of negatives and nothing reads errno (-fno-math-errno).
add_library(tidepile_dem_rounding INTERFACE)
target_compile_options(tidepile_dem_rounding INTERFACE -ffp-contract=off -fno-math-errno)
target_link_libraries(tidepile_dem PRIVATE tidepile_dem_rounding)
