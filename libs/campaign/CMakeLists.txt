# Statistics of campaign tables (issue 32): proportions with intervals, tests of independence.
tidepile_add_library(campaign
  SOURCES src/statistics.cpp src/campaign_table.cpp src/stats_layout.cpp
  DEPS tidepile::core tidepile::artifact)
