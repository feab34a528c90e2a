#include "forsense3d/viz/survey_report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace forsense3d::viz {
namespace {

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TreeRow Tree(const std::string& id, double dbh_cm, double x_m, double y_m) {
  TreeRow t;
  t.tree_id = id;
  t.diameter_cm[1].value = dbh_cm;
  t.straightness.value = 0.95;
  t.harvestable_m3.value = 0.1;
  t.position_m = {x_m, y_m, 0.0};
  t.position_frame = PositionFrame::kWorld;
  t.quality = TreeQuality::kGood;
  return t;
}

TEST(Base64, AsRfc4648Gives) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("M"), "TQ==");
  EXPECT_EQ(Base64("Ma"), "TWE=");
  EXPECT_EQ(Base64("Man"), "TWFu");
  EXPECT_EQ(Base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(SurveyReportHtml, TheStandItsTreesMapHistogramsAndPictures) {
  SurveyReportInput in;
  in.title = "Block <7>";
  in.source = "Measured from walk.bag";
  in.trees = {Tree("1", 30.0, 0.0, 0.0), Tree("2", 20.0, 2.5, 0.1), Tree("A-3", NAN, 5.0, -0.1)};
  in.trees[1].tag = "<b>oak</b>";
  in.trees[1].latitude_deg = 47.5;
  in.trees[1].longitude_deg = 8.7;
  in.trees[2].forked = true;
  in.trees[2].fork_group = 4;
  TreeRow two_d = Tree("1", 31.0, 0.0, 0.0);
  two_d.method = Method::k2d;  // the 2D method's rows are not the stand's
  in.trees.push_back(two_d);
  in.survey_table = {{"row", "stems", "gaps_m"}, {"all", "3", ""}, {"1", "3", "7.5 0.0 0.0"}};
  in.pictures["2"] = {{"profile.png", "PNGDATA"}};
  const std::string html = SurveyReportHtml(in);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<title>Block &lt;7&gt;</title>"), std::string::npos);
  // The stand: 3 trees, 2 with a DBH, mean 25 cm, QMD sqrt((900 + 400) / 2).
  EXPECT_NE(html.find("<td>trees</td><td>3</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>trees with a DBH</td><td>2</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>mean DBH (cm)</td><td>25.0</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>quadratic mean DBH (cm)</td><td>25.5</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>forked stems</td><td>1</td>"), std::string::npos);
  // One table row per tree, the tag escaped; one circle per positioned tree, one gap.
  const size_t body = html.find("<tbody>"), end = html.find("</tbody>");
  EXPECT_EQ(Count(html.substr(body, end - body), "<tr>"), 3u);
  EXPECT_NE(html.find("&lt;b&gt;oak&lt;/b&gt;"), std::string::npos);
  EXPECT_EQ(html.find("<b>oak"), std::string::npos);
  EXPECT_EQ(Count(html, "<circle"), 3u);
  EXPECT_EQ(Count(html, "class=\"gap\""), 1u);
  EXPECT_NE(html.find("tree 2: DBH 20.0 cm, 47.5000000, 8.7000000"), std::string::npos);
  // Histograms and the picture, embedded.
  EXPECT_NE(html.find("<svg id=\"dbh\""), std::string::npos);
  EXPECT_NE(html.find("<svg id=\"straightness\""), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64," + Base64("PNGDATA") + "\""),
            std::string::npos);
  EXPECT_NE(html.find("<script>"), std::string::npos);    // the table's sorting
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);  // nothing from the network
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
}

TEST(SurveyReportHtml, ASingleTreeWithoutPositionsHasNoMap) {
  SurveyReportInput in;
  TreeRow t = Tree("1", 31.2, NAN, NAN);
  t.position_frame.reset();
  in.trees = {t};
  const std::string html = SurveyReportHtml(in);
  EXPECT_EQ(html.find("<svg id=\"map\""), std::string::npos);
  EXPECT_NE(html.find("<td>31.20</td>"), std::string::npos);
}

}  // namespace
}  // namespace forsense3d::viz
