// The angular width of a section's arc, N_BH of Eq. (18) in Xiang, Fei and Zhang (Sensors 2025,
// 25, 5060), from two estimates: the runs' half-pixel edges (fitted along the edge window) and
// the tangents from the circle fit's centre through each line's outermost point, combined by
// their standard errors (docs/measurement.md). Widths are tan(b_B - b_c) - tan(b_A - b_c): the
// chord AB's length over its depth in the section turned to its centre bearing b_c.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/measure/circle_fit.hpp"
#include "forsense3d/measure/scanlines.hpp"
#include "forsense3d/measure/section_arc.hpp"

namespace forsense3d {

/// Where the section's angular width comes from.
enum class SectionWidth {
  kTangents,    ///< the tangents from the circle fit's centre through each line's outermost point
  kPixelEdges,  ///< the half-pixel edges of the runs, fitted along the edge window
  kCombined,    ///< both, weighted by their standard errors
};
const char* ToString(SectionWidth width);
/// "tangents", "pixel-edges" or "combined"; throws std::invalid_argument otherwise.
SectionWidth ParseSectionWidth(const std::string& name);

/// One side's half-pixel edge positions `pos` (pixels along the scan lines) on the scan lines
/// `line`, fitted by a straight line and evaluated at `line0`. Lines off the fit by more than
/// a pixel and three robust sigmas (a knot, a mixed pixel) are dropped once. The standard
/// error is the larger of the residuals' and the quantisation's: a quantised straight edge
/// that crosses k pixel columns over the window has its fitted position off by at most
/// sqrt(1/12) / sqrt(1 + k) pixel in RMS (sqrt(1/12) when it crosses none, as for one line;
/// section_width_test checks this by simulation).
struct EdgeLine {
  bool ok = false;        ///< false: fewer than 3 lines, or all on one line
  double at_px = 0.0;     ///< the fitted edge at line0, pixels along the scan line
  double sigma_px = 0.0;  ///< its standard error, pixels
  int num_lines = 0;      ///< lines the fit kept
};
EdgeLine FitEdgeLine(const std::vector<double>& line, const std::vector<double>& pos, double line0);

/// The two tangent directions of every band line (radians in the stem frame's section plane,
/// as ArcLine::lo_rad / hi_rad), lo < hi.
struct LineTangents {
  std::vector<double> lo_rad, hi_rad;
};
/// The half-pixel edges of the band lines.
LineTangents HalfPixelTangents(const SectionArc& arc);
/// Mean over the lines of tan(hi - bearing) - tan(lo - bearing).
double MeanWidthTan(const LineTangents& tangents, double bearing_rad);

/// The width from the runs' half-pixel edges.
struct PixelEdgeWidth {
  double band_width_tan = 0.0;  ///< the band lines' own half-pixel edges
  double width_tan = 0.0;       ///< the band's edges, or the edge window's fit where it agrees
  bool window_fit = false;      ///< the edge window's line fit gave the width
  double sigma_px = 0.0;        ///< that fit's standard error, pixels (0 without it)
  int num_lines = 0;            ///< scan lines that fit kept (the smaller side's)
};
/// The band's half-pixel edges, replaced by each side's edges fitted along the edge window
/// (FitEdgeLine, read at the scan line of the height) where that fit agrees with the band's
/// own within a pixel and 3 sigma: the window reaches beyond the band, where a fork, a branch
/// or the flare may start.
PixelEdgeWidth MeasurePixelEdgeWidth(const SectionArc& arc,
                                     const Intrinsics& intrinsics,
                                     ScanAxis scan_axis);

/// The paper's "not transformed" width: the mean run length over the focal length.
double PixelCountWidthTan(const SectionArc& arc, const Intrinsics& intrinsics, ScanAxis scan_axis);

/// Moves each line's tangents to those from the camera to the circle centred at
/// `centre_in_stem_m` (stem-frame section plane) through the line's outermost arc point that
/// `keep` holds (an end pixel off the circle is mixed, and the edge lies inside it), each kept
/// within the bracket its pixels allow. A tangent the geometry cannot give stays as it was.
void FitTangentsToCircle(const SectionArc& arc,
                         const Eigen::Vector2d& centre_in_stem_m,
                         const std::vector<uint8_t>& keep,
                         LineTangents* tangents);

/// Lag-one correlation (0-0.95) of the circle's radial residuals between neighbouring kept
/// points of each band line (`circle` in section coordinates).
double ResidualCorrelation(const SectionArc& arc,
                           const CircleFitResult& circle,
                           const std::vector<uint8_t>& keep);

/// The combination of the two widths.
struct WidthCombination {
  double width_tan = 0.0;
  double tangent_weight = 0.0;    ///< share of the tangents (0-1)
  double tangent_sigma_px = 0.0;  ///< the tangents' standard error, pixels
  double pixel_sigma_px = 0.0;    ///< the pixel edges', pixels (huge when they are unusable)
};
/// The inverse-variance mean of the tangents' width (standard error: the circle's diameter's
/// over the section's depth, inflated by the AR(1) factor sqrt((1 + rho) / (1 - rho)) of the
/// residuals' lag-one correlation rho, since neighbouring pixels' depth noise is not
/// independent) and the pixel edges' (their fit's standard error, or half-pixel quantisation
/// sqrt(2/12) px for the band's edges; not usable when most band lines have a soft end).
WidthCombination CombineWidths(double tangent_width_tan,
                               const PixelEdgeWidth& pixel,
                               const SectionArc& arc,
                               const CircleFitResult& circle,
                               double residual_correlation,
                               double mean_chord_depth_m,
                               double focal_along_lines_px);

}  // namespace forsense3d
