# tests of libs/granular and tidepile-sandpile (issue 4)
tidepile_add_test(test_granular_radii LABELS unit SOURCES test_radius_distribution.cpp DEPS tidepile::granular)
tidepile_add_test(test_sandpile_stage LABELS physics slow SOURCES test_sandpile_stage.cpp
                  DEPS tidepile::granular tidepile::artifact)
add_dependencies(test_sandpile_stage tidepile-sandpile)
tidepile_add_test(test_small_scene LABELS physics SOURCES test_small_scene.cpp
                  DEPS tidepile::granular tidepile::artifact yaml-cpp)
add_dependencies(test_small_scene tidepile-sandpile)
tidepile_add_test(test_pile_metrics LABELS unit SOURCES test_pile_metrics.cpp DEPS tidepile::granular)
