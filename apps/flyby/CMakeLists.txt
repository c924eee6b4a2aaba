# tidepile-flyby (issue 5): body.h5 -> flyby.h5
tidepile_add_app(flyby SOURCES main.cpp DEPS tidepile::cli tidepile::body)
tidepile_stage_schemas(flyby ARTIFACT)
