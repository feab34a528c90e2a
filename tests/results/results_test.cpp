#include "forsense3d/results/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace forsense3d {
namespace {

TEST(FrameRow, AHeightMeasuredWhereOnlyBreastHeightIsOutOfView) {
  FrameRow r;
  r.status = MeasureStatus::kHeightOutOfView;  // a close-up of the foot
  r.height_status = {MeasureStatus::kOk, MeasureStatus::kHeightOutOfView, std::nullopt};
  EXPECT_TRUE(r.HeightOk(0));
  EXPECT_FALSE(r.HeightOk(1));
  EXPECT_FALSE(r.HeightOk(2));
  r.status = MeasureStatus::kFitDisagreement;  // a failed breast height: nothing counts
  EXPECT_FALSE(r.HeightOk(0));
  r.status = MeasureStatus::kOk;
  EXPECT_TRUE(r.HeightOk(2));
}

TEST(TreeQuality, FromTheOkFrames) {
  EXPECT_EQ(QualityOf(0), TreeQuality::kNoOkFrames);
  EXPECT_EQ(QualityOf(2), TreeQuality::kFewFrames);
  EXPECT_EQ(QualityOf(3), TreeQuality::kGood);
  for (TreeQuality q : {TreeQuality::kGood, TreeQuality::kFewFrames, TreeQuality::kNoOkFrames})
    EXPECT_EQ(ParseTreeQuality(ToString(q)), q);
}

TEST(PositionFrame, EachFrameReadsBackFromItsName) {
  for (PositionFrame f : {PositionFrame::kWorld, PositionFrame::kOdometry, PositionFrame::kCamera})
    EXPECT_EQ(ParsePositionFrame(ToString(f)), f);
  EXPECT_STREQ(ToString(PositionFrame::kOdometry), "odometry");
  EXPECT_THROW(ParsePositionFrame("map"), std::invalid_argument);
}

TEST(LogPlan, EachPlanReadsBackFromItsName) {
  EXPECT_EQ(ParseLogPlan(ToString(LogPlan::kFrame)), LogPlan::kFrame);
  EXPECT_EQ(ParseLogPlan(ToString(LogPlan::kTree)), LogPlan::kTree);
  EXPECT_THROW(ParseLogPlan("optimal"), std::invalid_argument);
}

TEST(FrameRow, NotMeasuredIsNanAndValuesComeByQuantity) {
  FrameRow r;
  for (Quantity q : kQuantities) EXPECT_TRUE(std::isnan(r.Value(q)));
  EXPECT_TRUE(std::isnan(r.lean_deg));
  EXPECT_FALSE(r.ok());
  r.diameter_cm[1] = 31.5;
  r.straightness = 0.97;
  EXPECT_DOUBLE_EQ(r.Value(Quantity::kDbh), 31.5);
  EXPECT_DOUBLE_EQ(r.Value(Quantity::kStraightness), 0.97);
  TreeRow t;
  t.diameter_cm[0].value = 40.0;
  EXPECT_DOUBLE_EQ(t.Get(Quantity::kD030).value, 40.0);
  EXPECT_TRUE(std::isnan(t.Get(Quantity::kStraightness).value));
}

}  // namespace
}  // namespace forsense3d
