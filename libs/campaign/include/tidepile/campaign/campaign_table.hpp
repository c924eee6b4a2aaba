#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace tidepile::campaign {

/// A campaign table as the runner writes it (campaign.csv: the matrix axes, then per varying stage
/// `STAGE.status`, `STAGE.wall_time_s [s]` and `STAGE.NAME [unit]`), or several shards of one
/// campaign concatenated: the input of the campaign statistics (issue 32).
struct CampaignTable {
  std::vector<std::string> sources;  ///< the files, in the order read
  std::vector<std::string> columns;  ///< the header's names, units included
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row_origin;  ///< "FILE:LINE" of each row, for messages

  /// The column named `name`, with or without its " [unit]"; an InputError naming the sources
  /// and the columns there are otherwise.
  [[nodiscard]] std::size_t column(const std::string& name) const;
  /// The matrix axes: the columns without a stage's prefix.
  [[nodiscard]] std::vector<std::string> axes() const;
  /// A cell as a number: an InputError naming FILE:LINE, the column and the value otherwise.
  [[nodiscard]] double number(std::size_t row, std::size_t col) const;
};

/// Reads a campaign.csv; a row whose cell count is not the header's is an InputError (file:line).
CampaignTable read_campaign_csv(const std::filesystem::path& file);

/// The rows of shards of one campaign, in order, with the union of their columns (a cell a shard
/// lacks is empty). Their axes must be the same (in any order), and no matrix point may come twice:
/// an InputError names the shard or the rows.
CampaignTable concatenate(const std::vector<CampaignTable>& shards);

}  // namespace tidepile::campaign
