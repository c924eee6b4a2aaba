tidepile_add_app(params SOURCES main.cpp DEPS tidepile::cli tidepile::dem)
tidepile_stage_schemas(params)
