// tidepile-campaign-stats: what a campaign says with its uncertainty (paper §3.3: "small-scale
// avalanches are widely distributed and manifest independently of the asteroid orientation and
// the sandpile location"). Reads the runner's campaign.csv, or its shards, and gives per group (a
// material) the probability that a run has an event with its Wilson interval, and for each factor
// (a site, a trajectory set) a test of independence: Pearson's χ² and a permutation test.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <functional>
#include <map>
#include <sstream>

#include "tidepile/artifact/writer.hpp"
#include "tidepile/campaign/campaign_table.hpp"
#include "tidepile/campaign/statistics.hpp"
#include "tidepile/campaign/stats_layout.hpp"
#include "tidepile/cli/stage.hpp"
#include "tidepile/core/error.hpp"

using namespace tidepile;

namespace {

cli::StageSpec make_spec() {
  cli::ParamTable t;
  t.text("stage", "avalanche", "the stage whose column says whether a run had an event")
      .text("event_column", "summary.event_count", "that column (without its unit)")
      .real("event_above", "1", 0.0, "a run has an event when its column exceeds this")
      .text("group_axis", "material", "the axis whose values are the groups (one probability each)")
      .text("factors", "site,trajectory_set",
            "comma-separated axes across which independence is tested within each group; trajectory_set is the "
            "paper's sets A (trajectories 1-4), B (5-8), C (9-12) of the trajectory axis (§3.2)")
      .text("describe",
            "summary.displaced_grains_against_reference,summary.max_displacement_against_reference_over_radius",
            "comma-separated columns of that stage whose distribution per group is given (quartiles, range)")
      .real("confidence", "1", 0.90, "two-sided confidence of the intervals", {0.5, 1.0, false, false})
      .integer("permutations", "1", 9999, "relabellings of the permutation test", cli::at_least(99))
      .integer("planned_runs", "1", 0,
               "the runs the campaign plans (its matrix points), so that a report says how many of them it rests on; "
               "0: not stated",
               cli::non_negative())
      .real("power", "1", 0.80, "power at which each test's detectable difference is stated", {0.5, 1.0, false, false})
      .integer("power_trials", "1", 2000, "simulated campaigns per difference tried for that power", cli::at_least(100))
      .integer("seed", "1", 1, "seed of the relabellings (the same table gives the same p)", cli::non_negative());
  return {"campaign-stats",
          "Event probabilities with intervals and tests of independence from a campaign table",
          "Reads campaign.csv tables (the runner's, or shards of one campaign, concatenated) and writes per group "
          "the probability that a finished run had an event (Wilson score interval) and, per group and factor, "
          "Pearson's chi-square test of independence with its permutation p-value.",
          std::move(t),
          {{"table", "campaign.csv", "campaign tables (shards concatenated in order)", true, true, true}},
          &campaign::campaign_stats_layout(),
          "campaign_stats.h5",
          {}};
}

/// The paper's trajectory sets (§3.2): "A denoting trajectories 1–4, B denoting trajectories
/// 5–8, and C denoting trajectories 9–12".
std::string trajectory_set(const std::string& trajectory, const std::string& where) {
  const int n = std::atoi(trajectory.c_str());
  if (n < 1 || n > 12) throw InputError(InputProblem{where, "trajectory", "'" + trajectory + "'", "1 to 12"});
  return n <= 4 ? "A" : n <= 8 ? "B" : "C";
}

std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

/// The finished rows of the campaign, by group.
struct Rows {
  campaign::CampaignTable table;
  std::size_t event_column = 0;
  std::map<std::string, std::vector<std::size_t>> of_group;
  std::int64_t excluded = 0;  ///< rows whose stage did not finish
};

Rows finished_rows(const cli::StageContext& ctx) {
  const cli::Params& p = ctx.params;
  std::vector<campaign::CampaignTable> shards;
  for (const auto& [tag, path] : ctx.gathered("table")) shards.push_back(campaign::read_campaign_csv(path));
  Rows rows;
  rows.table = campaign::concatenate(shards);
  const std::string stage = p.text("stage");
  const std::size_t status = rows.table.column(stage + ".status");
  rows.event_column = rows.table.column(stage + "." + p.text("event_column"));
  const std::size_t group = rows.table.column(p.text("group_axis"));
  for (std::size_t r = 0; r < rows.table.rows.size(); ++r) {
    const std::string& s = rows.table.rows[r][status];
    if (s == "ran" || s == "cached") {
      rows.of_group[rows.table.rows[r][group]].push_back(r);
    } else {
      ++rows.excluded;
    }
  }
  return rows;
}

/// /groups: each group's event probability and its interval; returns the widest interval.
double write_probabilities(artifact::Writer& w, const Rows& rows, const cli::Params& p,
                           const std::function<bool(std::size_t)>& has_event) {
  std::vector<std::string> names;
  std::vector<double> runs, events, probability, low, high;
  double widest = 0;
  for (const auto& [group, members] : rows.of_group) {
    std::int64_t k = 0;
    for (const auto r : members) k += has_event(r) ? 1 : 0;
    const auto prop = campaign::wilson_interval(k, static_cast<std::int64_t>(members.size()), p.real("confidence"));
    names.push_back(group);
    runs.push_back(static_cast<double>(prop.runs));
    events.push_back(static_cast<double>(prop.events));
    probability.push_back(prop.estimate);
    low.push_back(prop.low);
    high.push_back(prop.high);
    widest = std::max(widest, prop.high - prop.low);
    spdlog::info("{} = {}: {} of {} runs with an event, p = {:.3f}, {:.0f} % interval [{:.3f}, {:.3f}]",
                 p.text("group_axis"), group, prop.events, prop.runs, prop.estimate, 100 * p.real("confidence"),
                 prop.low, prop.high);
  }
  w.write_strings("/groups/name", names);
  w.write("/groups/runs", runs);
  w.write("/groups/events", events);
  w.write("/groups/probability", probability);
  w.write("/groups/low", low);
  w.write("/groups/high", high);
  return widest;
}

/// /tests/FACTOR: per group, the test of independence across the factor's levels; returns the
/// largest Monte Carlo standard error of a permutation p.
double write_tests(artifact::Writer& w, const Rows& rows, const cli::Params& p, const std::string& factor,
                   const std::function<bool(std::size_t)>& has_event) {
  const bool sets = factor == "trajectory_set";
  const std::size_t col = rows.table.column(sets ? "trajectory" : factor);
  std::vector<double> statistic, dof, p_chi, p_perm, detectable;
  double p_error = 0;
  for (const auto& [group, members] : rows.of_group) {
    std::vector<std::string> level;
    std::vector<bool> event;
    std::map<std::string, std::int64_t> runs_of_level;
    double events = 0;
    for (const auto r : members) {
      const std::string& cell = rows.table.rows[r][col];
      level.push_back(sets ? trajectory_set(cell, rows.table.row_origin[r]) : cell);
      event.push_back(has_event(r));
      ++runs_of_level[level.back()];
      events += event.back() ? 1 : 0;
    }
    std::vector<std::int64_t> design;
    for (const auto& [name, runs] : runs_of_level) design.push_back(runs);
    detectable.push_back(campaign::detectable_difference(
        design, events / static_cast<double>(members.size()), 1 - p.real("confidence"), p.real("power"),
        p.integer("power_trials"), static_cast<std::uint64_t>(p.integer("seed"))));
    const auto test =
        campaign::independence(level, event, p.integer("permutations"), static_cast<std::uint64_t>(p.integer("seed")));
    statistic.push_back(test.statistic);
    dof.push_back(test.dof);
    p_chi.push_back(test.p_chi_square);
    p_perm.push_back(test.p_permutation);
    if (test.permutations > 0)
      p_error = std::max(
          p_error, std::sqrt(test.p_permutation * (1 - test.p_permutation) / static_cast<double>(test.permutations)));
    spdlog::info(
        "{} = {}, across {}: chi-square {:.3f} on {} dof, p = {:.3g} (chi-square), {:.3g} (permutation); detects a "
        "difference of {:.2f} between halves of the levels with power {:.2f}",
        p.text("group_axis"), group, factor, test.statistic, test.dof, test.p_chi_square, test.p_permutation,
        detectable.back(), p.real("power"));
  }
  const std::string g = "/tests/" + factor + "/";
  w.write(g + "statistic", statistic);
  w.write(g + "dof", dof);
  w.write(g + "p_chi_square", p_chi);
  w.write(g + "p_permutation", p_perm);
  w.write(g + "detectable_difference", detectable);
  return p_error;
}

/// The q-quantile of sorted values, interpolated linearly between order statistics (Hyndman & Fan
/// 1996, definition 7: numpy's and R's default).
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return NAN;
  const double at = q * static_cast<double>(sorted.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(at));
  const std::size_t above = std::min(below + 1, sorted.size() - 1);
  return sorted[below] + (at - static_cast<double>(below)) * (sorted[above] - sorted[below]);
}

/// /distributions/COLUMN: per group, the range and quartiles of a column over the finished runs.
void write_distribution(artifact::Writer& w, const Rows& rows, const std::string& column) {
  const std::size_t col = rows.table.column(column);
  std::map<std::string, std::vector<double>> of;
  for (const auto& [group, members] : rows.of_group) {
    std::vector<double> values;
    for (const auto r : members) values.push_back(rows.table.number(r, col));
    std::sort(values.begin(), values.end());
    for (const auto& [name, q] :
         {std::pair{"min", 0.0}, {"quartile_low", 0.25}, {"median", 0.5}, {"quartile_high", 0.75}, {"max", 1.0}})
      of[name].push_back(quantile(values, q));
    spdlog::info("{}: {} over {} runs: median {:.4g}, quartiles [{:.4g}, {:.4g}], range [{:.4g}, {:.4g}]", group,
                 column, values.size(), of["median"].back(), of["quartile_low"].back(), of["quartile_high"].back(),
                 of["min"].back(), of["max"].back());
  }
  for (const auto& [name, values] : of) w.write("/distributions/" + column + "/" + name, values);
}

/// /runs: the finished runs with their axes and event column, in table order (a report's heat map).
void write_runs(artifact::Writer& w, const Rows& rows, const std::vector<std::string>& axes) {
  std::vector<std::size_t> finished;
  for (const auto& [group, members] : rows.of_group) finished.insert(finished.end(), members.begin(), members.end());
  std::sort(finished.begin(), finished.end());
  for (const auto& axis : axes) {
    const std::size_t col = rows.table.column(axis);
    std::vector<std::string> values;
    for (const auto r : finished) values.push_back(rows.table.rows[r][col]);
    w.write_strings("/runs/axes/" + axis, values);
  }
  std::vector<double> event_value;
  for (const auto r : finished) event_value.push_back(rows.table.number(r, rows.event_column));
  w.write("/runs/event_value", event_value);
}

void run(cli::StageContext& ctx) {
  const cli::Params& p = ctx.params;
  const Rows rows = finished_rows(ctx);
  const std::function<bool(std::size_t)> has_event = [&](std::size_t r) {
    return rows.table.number(r, rows.event_column) > p.real("event_above");
  };
  artifact::Writer w(ctx.output, campaign::campaign_stats_layout());
  const double widest = write_probabilities(w, rows, p, has_event);
  double p_error = 0;
  for (const auto& factor : split(p.text("factors")))
    p_error = std::max(p_error, write_tests(w, rows, p, factor, has_event));
  for (const auto& column : split(p.text("describe"))) write_distribution(w, rows, p.text("stage") + "." + column);
  write_runs(w, rows, rows.table.axes());
  double counted = 0;
  for (const auto& [group, members] : rows.of_group) counted += static_cast<double>(members.size());
  w.write_scalar("/summary/runs", counted);
  w.write_scalar("/summary/excluded_rows", static_cast<double>(rows.excluded));
  const auto planned = p.integer("planned_runs");
  w.write_scalar("/summary/planned_runs", planned > 0 ? static_cast<double>(planned) : NAN);
  w.commit(ctx.provenance(
      {{"interval_width_max", widest, "1", "widest confidence interval of a group's probability"},
       {"permutation_p_standard_error_max", p_error, "1", "largest Monte Carlo standard error of a permutation p"}}));
}

}  // namespace

int main(int argc, char** argv) { return cli::run_stage(argc, argv, make_spec(), run); }
