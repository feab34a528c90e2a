// A survey's report for a forest owner: one self-contained HTML file (no network) with the
// stand's figures, a sortable tree table, a map of the trees, DBH and straightness histograms
// and each tree's pictures (`forsense3d report`).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "forsense3d/results/results.hpp"

namespace forsense3d::viz {

struct SurveyReportInput {
  std::string title = "forsense3d survey";
  std::string source;          ///< what was measured (results.json's capture), shown as given
  std::vector<TreeRow> trees;  ///< trees.csv's rows (the point-cloud method's are reported)
  /// survey.csv's records (a header, then the plot's line and one per planted row); empty
  /// without a survey.
  std::vector<std::vector<std::string>> survey_table;
  /// Each tree's pictures by tree id: (file name, PNG bytes), embedded in the page.
  std::map<TreeId, std::vector<std::pair<std::string, std::string>>> pictures;
};

/// The report's HTML: the stand's figures (trees, with DBH, mean DBH, quadratic mean DBH, basal
/// area, harvestable volume, forked stems, rows and gaps), survey.csv as a table, the trees'
/// table (DBH, the 0.3 and 2.7 m diameters, outline DBH, straightness, lean, volume, quality,
/// fork group, tag, position, latitude and longitude; sorted by a click on a column's head),
/// an SVG map of the trees (a circle per tree at its position, its size the DBH, the gaps as
/// crosses; latitude and longitude in each tree's title where known), SVG histograms of DBH
/// (2 cm bins) and straightness (0.01 bins), and each tree's pictures as data: URLs. Text from
/// the rows is escaped.
std::string SurveyReportHtml(const SurveyReportInput& input);

/// `bytes` in base64 (RFC 4648), for data: URLs.
std::string Base64(const std::string& bytes);

}  // namespace forsense3d::viz
