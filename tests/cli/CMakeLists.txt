tidepile_add_test(test_cli_params LABELS unit SOURCES test_params.cpp DEPS tidepile::cli)
tidepile_add_test(test_stage_cli LABELS unit SOURCES test_stage_cli.cpp DEPS tidepile::core)
add_dependencies(test_stage_cli tidepile-params tidepile-rubblepile tidepile-flyby)
