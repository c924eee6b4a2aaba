#include "tidepile/campaign/stats_layout.hpp"

namespace tidepile::campaign {

const artifact::Layout& campaign_stats_layout() {
  using artifact::DType;
  static const artifact::Layout layout = artifact::with_rows(
      artifact::Layout{
          "tidepile.campaign_stats",
          1,
          "Event probabilities of a campaign per group, with intervals, and tests of independence per factor",
          {{"/groups/name", DType::str, {-1}, "", "group (a value of group_axis)"},
           {"/groups/runs", DType::f64, {-1}, "1", "finished runs of the group"},
           {"/groups/events", DType::f64, {-1}, "1", "runs whose event column exceeds event_above"},
           {"/groups/probability", DType::f64, {-1}, "1", "events / runs (NaN: no run)", true, false, "", true},
           {"/groups/low", DType::f64, {-1}, "1", "Wilson interval, lower bound"},
           {"/groups/high", DType::f64, {-1}, "1", "Wilson interval, upper bound"},
           {"/tests/*/statistic", DType::f64, {-1}, "1", "Pearson's chi-square across the factor's levels"},
           {"/tests/*/dof", DType::f64, {-1}, "1", "its degrees of freedom (levels with runs - 1)"},
           {"/tests/*/p_chi_square", DType::f64, {-1}, "1", "p from the chi-square distribution"},
           {"/tests/*/p_permutation", DType::f64, {-1}, "1", "p from relabelling the runs"},
           {"/tests/*/detectable_difference",
            DType::f64,
            {-1},
            "1",
            "the difference in probability between two halves of the levels that the chi-square test detects with "
            "the stated power at 1 - confidence, with these runs per level (NaN: not even a difference of 1)",
            true,
            false,
            "",
            true},
           {"/distributions/*/min",
            DType::f64,
            {-1},
            "",
            "per group: the column's smallest value (unit: the column's)",
            true,
            false,
            "",
            true},
           {"/distributions/*/quartile_low",
            DType::f64,
            {-1},
            "",
            "its 25th percentile (linear interpolation)",
            true,
            false,
            "",
            true},
           {"/distributions/*/median", DType::f64, {-1}, "", "its median", true, false, "", true},
           {"/distributions/*/quartile_high", DType::f64, {-1}, "", "its 75th percentile", true, false, "", true},
           {"/distributions/*/max", DType::f64, {-1}, "", "its largest value", true, false, "", true},
           {"/runs/axes/*", DType::str, {-1}, "", "per finished run: its value of each matrix axis"},
           {"/runs/event_value", DType::f64, {-1}, "", "per finished run: its event column (unit: the column's)"},
           {"/summary/runs", DType::f64, {}, "1", "finished runs counted"},
           {"/summary/excluded_rows", DType::f64, {}, "1", "rows whose stage had not finished (failed, skipped)"},
           {"/summary/planned_runs",
            DType::f64,
            {},
            "1",
            "the campaign's planned runs (NaN: not stated)",
            true,
            false,
            "",
            true}}},
      {{"/groups/", "groups"}, {"/tests/*/", "groups"}, {"/distributions/*/", "groups"}, {"/runs/", "runs"}});
  return layout;
}

}  // namespace tidepile::campaign
