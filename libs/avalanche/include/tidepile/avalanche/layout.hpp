#pragma once
#include <functional>
#include <string>
#include <vector>

#include "tidepile/artifact/layout.hpp"
#include "tidepile/avalanche/analysis.hpp"

namespace tidepile::avalanche {

/// One headline number of avalanche.h5: a /summary scalar (collected by the runner into
/// campaign.csv) and a column of the CSV sidecar.
struct SummaryField {
  std::string name, unit, doc;
  std::function<double(const Analysis&)> value;
};
/// The summary, declared once: the layout, the artifact and the CSV row all come from it.
const std::vector<SummaryField>& summary_fields();

/// Layout of avalanche.h5 ("tidepile.avalanche", version 1), written by tidepile-avalanche.
const artifact::Layout& avalanche_layout();

/// The CSV sidecar: a header "name [unit],..." and one row of the summary values.
std::string summary_csv(const Analysis& analysis);

}  // namespace tidepile::avalanche
