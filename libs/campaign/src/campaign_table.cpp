#include "tidepile/campaign/campaign_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "tidepile/core/error.hpp"
#include "tidepile/core/text_file.hpp"

namespace tidepile::campaign {

namespace {

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string without_unit(const std::string& column) { return column.substr(0, column.find(" [")); }

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

std::size_t CampaignTable::column(const std::string& name) const {
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c] == name || without_unit(columns[c]) == name) return c;
  throw InputError(InputProblem{joined(sources), name, "no such column", "one of: " + joined(columns)});
}

double CampaignTable::number(std::size_t row, std::size_t col) const {
  const std::string& text = rows.at(row).at(col);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    throw InputError(InputProblem{row_origin.at(row), columns.at(col), "'" + text + "'", "a number"});
  return value;
}

CampaignTable read_campaign_csv(const std::filesystem::path& file) {
  const auto text = read_text_file(file);
  if (!text) throw InputError(InputProblem{file.string(), "", "nothing readable", "a campaign.csv"});
  CampaignTable t;
  t.sources = {file.string()};
  std::stringstream in(*text);
  std::string line;
  if (!std::getline(in, line) || line.empty())
    throw InputError(InputProblem{file.string() + ":1", "", "no header", "a campaign.csv header"});
  t.columns = cells(line);
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    auto row = cells(line);
    const std::string origin = fmt::format("{}:{}", file.string(), number);
    if (row.size() != t.columns.size())
      throw InputError(InputProblem{origin, "", fmt::format("{} cells", row.size()),
                                    fmt::format("{}, one per column of the header", t.columns.size())});
    t.rows.push_back(std::move(row));
    t.row_origin.push_back(origin);
  }
  return t;
}

std::vector<std::string> CampaignTable::axes() const {
  std::vector<std::string> names;
  for (const auto& c : columns)
    if (c.find('.') == std::string::npos) names.push_back(c);
  return names;
}

namespace {
/// A matrix point in two rows (a shard committed twice, shards that overlap) would count twice.
void reject_repeated_points(const CampaignTable& t) {
  std::vector<std::size_t> axis_columns;
  for (const auto& axis : t.axes()) axis_columns.push_back(t.column(axis));
  std::map<std::vector<std::string>, std::size_t> seen;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    std::vector<std::string> point;
    for (const auto c : axis_columns) point.push_back(t.rows[r][c]);
    const auto [it, fresh] = seen.emplace(point, r);
    if (!fresh)
      throw InputError(InputProblem{t.row_origin[r], "matrix point", joined(point),
                                    "each point once (it is also " + t.row_origin[it->second] + ")"});
  }
}
}  // namespace

CampaignTable concatenate(const std::vector<CampaignTable>& shards) {
  if (shards.empty()) return {};
  CampaignTable all = shards.front();
  auto sorted = [](std::vector<std::string> v) { return std::sort(v.begin(), v.end()), v; };
  const auto axes = sorted(all.axes());
  for (std::size_t s = 1; s < shards.size(); ++s) {
    const CampaignTable& shard = shards[s];
    if (sorted(shard.axes()) != axes)
      throw InputError(InputProblem{joined(shard.sources), "axes", joined(shard.axes()),
                                    "the axes of " + joined(shards.front().sources) + ": " + joined(all.axes())});
    // a stage that one instance serves in a shard (one trajectory: its flyby) has its columns in the
    // shard's campaign-shared.csv, not here: the union of columns, empty where a shard lacks one
    for (const auto& c : shard.columns)
      if (std::find(all.columns.begin(), all.columns.end(), c) == all.columns.end()) {
        all.columns.push_back(c);
        for (auto& row : all.rows) row.emplace_back();
      }
    for (std::size_t r = 0; r < shard.rows.size(); ++r) {
      std::vector<std::string> row(all.columns.size());
      for (std::size_t c = 0; c < shard.columns.size(); ++c) row[all.column(shard.columns[c])] = shard.rows[r][c];
      all.rows.push_back(std::move(row));
      all.row_origin.push_back(shard.row_origin[r]);
    }
    all.sources.insert(all.sources.end(), shard.sources.begin(), shard.sources.end());
  }
  reject_repeated_points(all);
  return all;
}

}  // namespace tidepile::campaign
