# Stiff and extreme cases of the numerical-quality study (issue 11), label numerics.
tidepile_add_test(test_extreme_cases LABELS numerics SOURCES test_extreme_cases.cpp DEPS tidepile::artifact)
add_dependencies(test_extreme_cases tidepile-rubblepile tidepile-flyby tidepile-forcing)
tidepile_add_test(test_stiff_cases LABELS numerics SOURCES test_stiff_cases.cpp DEPS tidepile::dem)
