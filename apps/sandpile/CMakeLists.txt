# tidepile-sandpile (issue 4): rough floor, funnel pour, settling -> sandpile.h5
tidepile_add_app(sandpile SOURCES main.cpp DEPS tidepile::cli tidepile::granular tidepile::dem)
tidepile_stage_schemas(sandpile ARTIFACT)
