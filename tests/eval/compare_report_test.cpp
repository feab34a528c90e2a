#include "forsense3d/eval/compare_report.hpp"

#include <gtest/gtest.h>

#include "../hand_made_comparison.hpp"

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

TEST(CompareReport, FormPerBowDirectionD030AndBucking) {
  // The hand-made tree bowed 3 cm towards the camera (sweep azimuth 0), seen from 0 to 3 m in
  // the first two frames and from 0.5 m up in the third.
  CaptureForComparison c = testing::HandMade();
  c.truth.trees[0].max_sagitta_cm = 3.0;
  c.truth.trees[0].d030_cm = 33.0;
  for (size_t i = 0; i < c.truth.frames.size(); ++i) {
    c.truth.frames[i].sweep_azimuth_deg = {5.0};
    c.truth.frames[i].stem_span_m = {std::array<double, 2>{i == 2 ? 0.5 : 0.0, 3.0}};
  }
  for (FrameRow& r : c.measurement.frames) {
    if (r.method != Method::k3d) continue;
    r.max_sagitta_cm = 2.5;
    r.straightness = 0.92;
    r.diameter_cm[HeightIndex(Quantity::kD030)] = 33.4;
    r.bucking_value = 10.0;
    r.fixed_logs_value = 8.0;
  }
  c.measurement.frames[2].bucking_value = c.measurement.frames[2].fixed_logs_value = NAN;
  const Comparison cmp = CompareWithTruth({c});
  EXPECT_EQ(cmp.bucking.frames, 2);
  EXPECT_DOUBLE_EQ(cmp.bucking.optimal_value, 20.0);
  EXPECT_DOUBLE_EQ(cmp.bucking.fixed_value, 16.0);
  const std::string tables = FormatComparisonTables(cmp);
  // Two frames see 0.3-2.7 m; the 3d method measured both: straightness off by 0.02, the
  // sagitta by 0.5 cm.
  EXPECT_NE(tables.find("| towards/away | 3d | 2 / 2 (100%) | 0.020 | +0.020 | 0.50 | -0.50 |"),
            std::string::npos)
      << tables;
  EXPECT_NE(tables.find("| all | 3d | 2 / 2 (100%) | 0.40 | +0.40 |"), std::string::npos)
      << tables;  // D0.3 over the two frames that see 0.3 m
  EXPECT_NE(tables.find("+25.0%"), std::string::npos) << tables;
}

TEST(CompareReport, DiametersAgainstAGirthTape) {
  // Without tape readings in the truth, no table; with them, the errors against the tape beside
  // those against the calipers (3d frames read 30.5 and 29.5: calipers 30.0, tape 30.4).
  EXPECT_EQ(FormatComparisonTables(CompareWithTruth({testing::HandMade()})).find("girth tape"),
            std::string::npos);
  CaptureForComparison c = testing::HandMade();
  c.truth.trees[0].tape_cm = {std::nan(""), 30.4, std::nan("")};
  const std::string tables = FormatComparisonTables(CompareWithTruth({c}));
  EXPECT_NE(tables.find("| frame | 3d | dbh_cm | 2 | 0.50 | 0.50 | -0.40 |"), std::string::npos)
      << tables;
}

TEST(CompareReport, TagsAreQuotedWhereTheyNeedIt) {
  CaptureForComparison c = testing::HandMade();
  c.truth.trees[0].tree_id = "plot 3, tree 42";
  for (FrameTruth& f : c.truth.frames) f.tree_ids = {"plot 3, tree 42"};
  EXPECT_NE(MatchedCsv(CompareWithTruth({c})).find(",\"plot 3, tree 42\","), std::string::npos);
}

}  // namespace
}  // namespace forsense3d
