#include "forsense3d/pipeline/compare_report.hpp"

#include <gtest/gtest.h>

#include "hand_made_comparison.hpp"

namespace forsense3d {
namespace {

TEST(CompareReport, AccuracyMatchedAndTables) {
  const Comparison c = CompareWithTruth({testing::HandMade()});
  const std::string csv = AccuracyCsv(c);
  EXPECT_EQ(csv.rfind("level,method,quantity,group,bin,n_expected,n,mae,rmse,bias,r2,", 0), 0u);
  EXPECT_NE(csv.find("frame,3d,dbh_cm,all,all,3,2,0.5000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nframe,2d,dbh_cm,all,all,3,3,"), std::string::npos) << csv;
  const std::string matched = MatchedCsv(c);
  EXPECT_NE(matched.find("frame,hand,f2,2d,dbh_cm,4,35.0000,30.0000,5.0000,3.500,12.00"),
            std::string::npos)
      << matched;
  EXPECT_NE(matched.find("\ntree,hand,,3d,dbh_cm,4,30.0000,30.0000,0.0000,"), std::string::npos)
      << matched;
  const std::string tables = FormatComparisonTables(c);
  EXPECT_NE(tables.find("| 2d | DBH | 3 / 3 |"), std::string::npos) << tables;
  EXPECT_NE(tables.find("| 10-15 deg |"), std::string::npos) << tables;
  EXPECT_NE(tables.find("| frame | 2d | 3 / 3 |"), std::string::npos) << tables;  // straightness
  EXPECT_NE(tables.find("| 3d | DBH | 1 |"), std::string::npos) << tables;        // repeatability
  // The baseline's column comes before the point-cloud method's.
  EXPECT_LT(tables.find("2d DBH"), tables.find("3d DBH")) << tables;
}

TEST(CompareReport, TagsAreQuotedWhereTheyNeedIt) {
  CaptureForComparison c = testing::HandMade();
  c.truth.trees[0].tree_id = "plot 3, tree 42";
  for (FrameTruth& f : c.truth.frames) f.tree_ids = {"plot 3, tree 42"};
  EXPECT_NE(MatchedCsv(CompareWithTruth({c})).find(",\"plot 3, tree 42\","), std::string::npos);
}

}  // namespace
}  // namespace forsense3d
