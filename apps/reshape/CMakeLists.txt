# tidepile-reshape (issue 10): body.h5 -> reshape.h5
tidepile_add_app(reshape SOURCES main.cpp DEPS tidepile::cli tidepile::reshape tidepile::body tidepile::dem)
tidepile_stage_schemas(reshape ARTIFACT)
