#include "forsense3d/measure/grabcut.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "forsense3d/core/robust_stats.hpp"

namespace forsense3d {

void GrabCutParams::Check() const {
  if (iterations < 1) throw std::invalid_argument("GrabCutParams: iterations must be >= 1");
  if (max_side_px < 32) throw std::invalid_argument("GrabCutParams: max_side_px must be >= 32");
  if (band_px < 1) throw std::invalid_argument("GrabCutParams: band_px must be >= 1");
}

namespace {

/// The trunk mask's classes on the depth grid: sure trunk near its centre line, probably trunk
/// out to its usual half width, leaks beyond.
enum : uint8_t { kOut = 0, kSure = 1, kProbable = 2, kLeak = 3 };

/// Each trunk pixel's class from its offset to the stem's centre line s = a + b * line
/// (Theil-Sen on a subsample of the runs' centres) in units of its usual width (the median run
/// length).
cv::Mat TrunkClasses(const PixelMask& trunk,
                     const ScanGrid& grid,
                     const std::vector<ScanRun>& runs) {
  std::vector<double> widths, slopes, offsets;
  for (const ScanRun& r : runs) widths.push_back(r.length());
  const double width = UpperMedian(widths);
  const size_t step = std::max<size_t>(1, runs.size() / 40);
  for (size_t i = 0; i < runs.size(); i += step)
    for (size_t j = i + step; j < runs.size(); j += step)
      if (runs[j].line != runs[i].line)
        slopes.push_back(static_cast<double>(runs[j].centre() - runs[i].centre()) /
                         (runs[j].line - runs[i].line));
  const double b = slopes.empty() ? 0.0 : UpperMedian(slopes);
  for (const ScanRun& r : runs) offsets.push_back(r.centre() - b * r.line);
  const double a = UpperMedian(offsets);
  cv::Mat cls = cv::Mat::zeros(trunk.height_px, trunk.width_px, CV_8UC1);
  for (const ScanRun& r : runs) {
    const double c = a + b * r.line;
    for (int s = r.first; s <= r.last; ++s) {
      int u, v;
      grid.Pixel(r.line, s, &u, &v);
      if (!trunk.at(u, v)) continue;
      const double off = std::abs(s - c);
      cls.at<uint8_t>(v, u) = off <= 0.25 * width          ? kSure
                              : off <= 0.575 * width + 1.0 ? kProbable
                                                           : kLeak;
    }
  }
  return cls;
}

/// The colour image's GrabCut labels, each pixel labelled through the depth pixel it sees:
/// sure and probable trunk as fore-ground, leaks and the band around the trunk as probable
/// background, the rest background. Counts the fore- and background pixels.
cv::Mat GrabCutLabels(const cv::Mat& cls,
                      const cv::Mat& near,
                      const Intrinsics& dk,
                      const Intrinsics& rk,
                      double scale,
                      cv::Size size,
                      int* n_fg,
                      int* n_bg) {
  cv::Mat gc(size.height, size.width, CV_8UC1);
  *n_fg = *n_bg = 0;
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const double ur = (x + 0.5) / scale - 0.5, vr = (y + 0.5) / scale - 0.5;
      const Eigen::Vector2d in_depth = MapPixel(rk, dk, ur, vr);
      const int u = static_cast<int>(std::lround(in_depth.x()));
      const int v = static_cast<int>(std::lround(in_depth.y()));
      uint8_t c = cv::GC_BGD;
      if (u >= 0 && v >= 0 && u < cls.cols && v < cls.rows) {
        const uint8_t k = cls.at<uint8_t>(v, u);
        c = k == kSure                             ? cv::GC_FGD
            : k == kProbable                       ? cv::GC_PR_FGD
            : k == kLeak || near.at<uint8_t>(v, u) ? cv::GC_PR_BGD
                                                   : cv::GC_BGD;
      }
      gc.at<uint8_t>(y, x) = c;
      *n_fg += c == cv::GC_FGD || c == cv::GC_PR_FGD;
      *n_bg += c == cv::GC_BGD || c == cv::GC_PR_BGD;
    }
  return gc;
}

/// The trunk pixels whose colour pixel GrabCut put in the background, removed.
void RemoveBackground(const cv::Mat& gc,
                      const Intrinsics& dk,
                      const Intrinsics& rk,
                      double scale,
                      GrabCutResult* out) {
  PixelMask& t = out->trunk;
  for (int v = 0; v < t.height_px; ++v)
    for (int u = 0; u < t.width_px; ++u) {
      const size_t i = static_cast<size_t>(v) * t.width_px + u;
      if (!t.data[i]) continue;
      const Eigen::Vector2d in_rgb = MapPixel(dk, rk, u, v);
      const double ur = in_rgb.x(), vr = in_rgb.y();
      const int x =
          std::clamp(static_cast<int>(std::lround((ur + 0.5) * scale - 0.5)), 0, gc.cols - 1);
      const int y =
          std::clamp(static_cast<int>(std::lround((vr + 0.5) * scale - 0.5)), 0, gc.rows - 1);
      const uint8_t c = gc.at<uint8_t>(y, x);
      if (c == cv::GC_BGD || c == cv::GC_PR_BGD) {
        t.data[i] = 0;
        ++out->removed_px;
      }
    }
}

}  // namespace

GrabCutResult RefineTrunkWithGrabCut(const PixelMask& trunk,
                                     ScanAxis axis,
                                     const Intrinsics& dk,
                                     const RgbImage& rgb,
                                     const Intrinsics& rk,
                                     const GrabCutParams& params) {
  params.Check();
  GrabCutResult out;
  out.trunk = trunk;
  if (rgb.empty() || rgb.width_px != rk.width_px || rgb.height_px != rk.height_px) return out;
  const ScanGrid grid{axis, trunk.width_px, trunk.height_px};
  const std::vector<ScanRun> runs = LongestRuns(grid, trunk.data);
  if (runs.size() < 3) return out;
  const cv::Mat cls = TrunkClasses(trunk, grid, runs);
  const cv::Mat mask(
      trunk.height_px, trunk.width_px, CV_8UC1, const_cast<uint8_t*>(trunk.data.data()));
  cv::Mat near;
  cv::dilate(mask > 0,
             near,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)),
             cv::Point(-1, -1),
             params.band_px);
  // The colour image, downscaled, labelled through the depth pixel each of its pixels sees.
  const double scale = std::min(
      1.0, static_cast<double>(params.max_side_px) / std::max(rgb.width_px, rgb.height_px));
  const int w = std::max(1, static_cast<int>(std::lround(rgb.width_px * scale)));
  const int h = std::max(1, static_cast<int>(std::lround(rgb.height_px * scale)));
  const cv::Mat full(rgb.height_px, rgb.width_px, CV_8UC3, const_cast<uint8_t*>(rgb.rgb.data()));
  cv::Mat img;
  cv::resize(full, img, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  int n_fg = 0, n_bg = 0;
  cv::Mat gc = GrabCutLabels(cls, near, dk, rk, scale, cv::Size(w, h), &n_fg, &n_bg);
  if (n_fg < 20 || n_bg < 20) return out;
  cv::Mat bgd, fgd;
  try {
    cv::grabCut(img, gc, cv::Rect(), bgd, fgd, params.iterations, cv::GC_INIT_WITH_MASK);
  } catch (const cv::Exception&) {
    return out;
  }
  RemoveBackground(gc, dk, rk, scale, &out);
  out.ran = true;
  return out;
}

}  // namespace forsense3d
