# tidepile-rubblepile (issue 5): body.h5
tidepile_add_app(rubblepile SOURCES main.cpp DEPS tidepile::cli tidepile::body tidepile::frames)
tidepile_stage_schemas(rubblepile ARTIFACT)
