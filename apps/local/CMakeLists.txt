tidepile_add_app(local SOURCES main.cpp DEPS tidepile::cli tidepile::local tidepile::granular tidepile::frames tidepile::dem)
tidepile_stage_schemas(local ARTIFACT)
