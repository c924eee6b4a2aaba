# tidepile-avalanche (issue 7): events, displaced grains and shape change of a local run -> avalanche.h5 + .csv
tidepile_add_app(avalanche SOURCES main.cpp DEPS tidepile::cli tidepile::avalanche tidepile::local tidepile::frames)
tidepile_stage_schemas(avalanche ARTIFACT)
