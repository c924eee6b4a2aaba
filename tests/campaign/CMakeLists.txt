tidepile_add_test(test_campaign_statistics LABELS unit SOURCES test_statistics.cpp DEPS tidepile::campaign)
tidepile_add_test(test_campaign_stats_stage LABELS workflow SOURCES test_campaign_stats_stage.cpp
                  DEPS tidepile::artifact tidepile::core)
add_dependencies(test_campaign_stats_stage tidepile-campaign-stats)
