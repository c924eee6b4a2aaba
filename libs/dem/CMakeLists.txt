tidepile_add_library(dem
  SOURCES src/material.cpp src/contact_params.cpp src/timestep.cpp src/contact_model.cpp src/particles.cpp src/walls.cpp src/analytic_cases.cpp src/thread_governor.cpp
          src/grain_sleep.cpp src/free_spin.cpp
          src/force_terms.cpp src/neighbours.cpp src/contact_pass.cpp src/simulation.cpp
          src/self_gravity.cpp
  DEPS tidepile::core OpenMP::OpenMP_CXX)
# Bit-identical results for any thread count need the same rounding in every inlined copy of
# the contact kernel: forbid the compiler from fusing a*b+c differently in different places.
target_compile_options(tidepile_dem PRIVATE -ffp-contract=off)
# sqrt without the errno branch: the kernel never takes roots of negatives and nothing reads errno.
target_compile_options(tidepile_dem PRIVATE -fno-math-errno)
