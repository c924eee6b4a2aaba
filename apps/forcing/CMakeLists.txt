tidepile_add_app(forcing SOURCES main.cpp DEPS tidepile::cli tidepile::frames tidepile::body)
tidepile_stage_schemas(forcing ARTIFACT)
