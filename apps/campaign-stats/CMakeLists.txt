# tidepile-campaign-stats (issue 32): a campaign table reduced to event probabilities with their
# intervals and tests of independence across sites and orientations -> campaign_stats.h5
tidepile_add_app(campaign-stats SOURCES main.cpp DEPS tidepile::cli tidepile::campaign)
tidepile_stage_schemas(campaign-stats ARTIFACT)
