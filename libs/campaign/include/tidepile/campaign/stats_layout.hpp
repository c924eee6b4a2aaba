#pragma once
#include "tidepile/artifact/layout.hpp"

namespace tidepile::campaign {

/// campaign_stats.h5 (tidepile-campaign-stats): per group the event probability with its interval,
/// per factor the tests of independence and the power they give, the distributions of the
/// described columns, and the finished runs themselves (a report's forest plot and heat map).
const artifact::Layout& campaign_stats_layout();

}  // namespace tidepile::campaign
