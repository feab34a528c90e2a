// The command line's pictures, plots and report: forsense3d_viz (VTK) in the on-demand module
// "drawing" (drawing_module.cpp; core/module.hpp), so that only `render`, `compare` and
// `report` load VTK and the rest start at once.
#pragma once

#include <string>

#include "forsense3d/viz/compare_plots.hpp"
#include "forsense3d/viz/frame_pictures.hpp"
#include "forsense3d/viz/headless.hpp"
#include "forsense3d/viz/survey_report.hpp"

namespace forsense3d::tools {

/// The viz functions the commands call, from the module.
struct Drawing {
  viz::DisplayStatus (*ensure_display)();
  viz::ComparePlotsResult (*write_compare_plots)(const Comparison&, const std::string&);
  viz::FramePicturesResult (*write_frame_pictures)(const viz::FrameView&, const std::string&);
  std::string (*survey_report_html)(const viz::SurveyReportInput&);
};

/// Loads the module on first use. Throws std::runtime_error saying why it cannot be loaded.
const Drawing& LoadDrawing();

}  // namespace forsense3d::tools
