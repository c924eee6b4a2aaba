tidepile_add_test(test_avalanche LABELS unit SOURCES test_avalanche.cpp DEPS tidepile::avalanche)
tidepile_add_test(test_avalanche_stage LABELS unit SOURCES test_avalanche_stage.cpp
  DEPS tidepile::avalanche tidepile::local tidepile::artifact)
add_dependencies(test_avalanche_stage tidepile-avalanche tidepile-rubblepile tidepile-flyby tidepile-forcing)
