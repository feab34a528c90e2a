// The module "drawing" (drawing.hpp): forsense3d_viz behind one C entry.
#include "drawing.hpp"
#include "forsense3d/core/module.hpp"

namespace forsense3d::tools {
namespace {

viz::DisplayStatus EnsureDisplay() { return viz::EnsureDisplay(); }
viz::ComparePlotsResult WriteComparePlots(const Comparison& c, const std::string& dir) {
  return viz::WriteComparePlots(c, dir);
}
viz::FramePicturesResult WriteFramePictures(const viz::FrameView& view, const std::string& dir) {
  return viz::WriteFramePictures(view, dir);
}
std::string SurveyReportHtml(const viz::SurveyReportInput& in) { return viz::SurveyReportHtml(in); }

}  // namespace
}  // namespace forsense3d::tools

FORSENSE3D_MODULE_BUILD_ENTRY

extern "C" __attribute__((visibility("default"))) const forsense3d::tools::Drawing*
forsense3d_drawing() {
  static const forsense3d::tools::Drawing drawing{forsense3d::tools::EnsureDisplay,
                                                  forsense3d::tools::WriteComparePlots,
                                                  forsense3d::tools::WriteFramePictures,
                                                  forsense3d::tools::SurveyReportHtml};
  return &drawing;
}
