#include "forsense3d/measure/method_2d.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace forsense3d {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// Depth lookups in upright (row, col) coordinates: index = base + row * row_step + col *
/// col_step into the row-major image.
struct UprightAccess {
  const float* depth = nullptr;
  long base = 0, row_step = 0, col_step = 0;

  UprightAccess(const DepthImage& image, const UprightView& view) : depth(image.depth_m.data()) {
    const long w = image.width_px, h = image.height_px;
    switch (view.down) {
      case UprightView::Down::kPlusV:
        base = 0, row_step = w, col_step = 1;
        break;
      case UprightView::Down::kMinusV:
        base = (h - 1) * w + (w - 1), row_step = -w, col_step = -1;
        break;
      case UprightView::Down::kPlusU:
        base = (h - 1) * w, row_step = 1, col_step = -w;
        break;
      case UprightView::Down::kMinusU:
        base = w - 1, row_step = -1, col_step = w;
        break;
    }
  }
  float at(int row, int col) const { return depth[base + row * row_step + col * col_step]; }
};

/// The depth band kept by the dynamic cutoff.
struct Cutoff {
  float near_m = 0.0f, far_m = 0.0f;
  bool Keep(float z) const { return z > 0.0f && z >= near_m && z <= far_m; }
};

/// The run of kept pixels on `row` (within [c0, c1]) nearest to `centre`: the run containing it,
/// else the one whose nearest pixel is closest, the right one on a tie (the ForSense paper: "the
/// segment closest to the middle pixel row was selected", read as the middle of the row).
bool NearestRun(const UprightAccess& img,
                const Cutoff& cut,
                int row,
                int c0,
                int c1,
                int centre,
                int max_gap,
                int* first,
                int* last) {
  int seed = -1;
  if (cut.Keep(img.at(row, centre))) {
    seed = centre;
  } else {
    for (int d = 1; centre - d >= c0 || centre + d <= c1; ++d) {
      if (centre + d <= c1 && cut.Keep(img.at(row, centre + d))) {
        seed = centre + d;
        break;
      }
      if (centre - d >= c0 && cut.Keep(img.at(row, centre - d))) {
        seed = centre - d;
        break;
      }
    }
  }
  if (seed < 0) return false;
  // Extends the run from `from` in direction `step`; up to `max_gap` pixels without depth are
  // bridged when a kept pixel follows them (0 = the paper's strictly continuous run).
  auto extend = [&](int from, int step) {
    int end = from;
    for (int c = from + step; c >= c0 && c <= c1; c += step) {
      if (cut.Keep(img.at(row, c))) {
        end = c;
        continue;
      }
      int gap = 0;
      while (gap < max_gap && c + step * gap >= c0 && c + step * gap <= c1 &&
             img.at(row, c + step * gap) == 0.0f)
        ++gap;
      const int next = c + step * gap;
      if (gap == 0 || next < c0 || next > c1 || !cut.Keep(img.at(row, next))) break;
      c = next;
      end = next;
    }
    return end;
  };
  const int a = extend(seed, -1), b = extend(seed, +1);
  *first = a;
  *last = b;
  return true;
}

Row2d MeasureRow(const UprightAccess& img,
                 const UprightView& view,
                 const Intrinsics& k,
                 const Cutoff& cut,
                 int row,
                 int c0,
                 int c1,
                 int centre,
                 int min_run_px,
                 int max_gap_px,
                 bool reject_cut) {
  Row2d r;
  r.row = row;
  if (!NearestRun(img, cut, row, c0, c1, centre, max_gap_px, &r.first_col, &r.last_col) ||
      r.last_col - r.first_col + 1 < min_run_px) {
    r.status = MeasureStatus::kTooFewPoints;
    return r;
  }
  double sum = 0.0;
  int n = 0;
  for (int c = r.first_col; c <= r.last_col; ++c)
    if (img.at(row, c) > 0.0f) sum += img.at(row, c), ++n;
  r.mean_depth_m = sum / n;
  r.midpoint_col = 0.5 * (r.first_col + r.last_col);
  // The stem's edges are the outer sides of its first and last pixel; each edge point takes
  // the depth of that pixel.
  const Eigen::Vector2d d_px = view.ImagePoint(row, r.first_col - 0.5);
  const Eigen::Vector2d e_px = view.ImagePoint(row, r.last_col + 0.5);
  r.left_edge_in_camera = Deproject(k, d_px.x(), d_px.y(), img.at(row, r.first_col));
  r.right_edge_in_camera = Deproject(k, e_px.x(), e_px.y(), img.at(row, r.last_col));
  r.a_m = 0.5 * (r.left_edge_in_camera.norm() + r.right_edge_in_camera.norm());
  r.b_m = 0.5 * (r.right_edge_in_camera - r.left_edge_in_camera).norm();
  r.diameter_cm = 100.0 * DiameterEq1(r.a_m, r.b_m);
  r.cut_by_crop = r.first_col == c0 || r.last_col == c1;
  r.status = r.cut_by_crop && reject_cut    ? MeasureStatus::kStemCutByEdge
             : std::isfinite(r.diameter_cm) ? MeasureStatus::kOk
                                            : MeasureStatus::kTooFewPoints;
  return r;
}

}  // namespace

double DiameterEq1(double a_m, double b_m) {
  if (!(b_m > 0.0) || !(a_m > b_m)) return kNan;
  return 2.0 *
         std::sqrt(a_m * a_m * b_m * b_m / (a_m * a_m - b_m * b_m));  // Eq. 1 of the ForSense paper
}

UprightView UprightView::Choose(const std::optional<Eigen::Vector3d>& g, int w, int h) {
  UprightView v;
  v.image_width_px = w;
  v.image_height_px = h;
  if (!g || !(std::hypot(g->x(), g->y()) > 1e-6)) return v;
  if (std::abs(g->y()) >= std::abs(g->x()))
    v.down = g->y() >= 0.0 ? Down::kPlusV : Down::kMinusV;
  else
    v.down = g->x() > 0.0 ? Down::kPlusU : Down::kMinusU;
  return v;
}

Eigen::Vector2d UprightView::ImagePoint(double row, double col) const {
  const double w1 = image_width_px - 1, h1 = image_height_px - 1;
  switch (down) {
    case Down::kPlusV:
      return {col, row};
    case Down::kMinusV:
      return {w1 - col, h1 - row};
    case Down::kPlusU:
      return {row, h1 - col};
    case Down::kMinusU:
      return {w1 - row, col};
  }
  return {col, row};
}

Eigen::Vector2d UprightView::UprightPoint(double u, double v) const {
  const double w1 = image_width_px - 1, h1 = image_height_px - 1;
  switch (down) {
    case Down::kPlusV:
      return {v, u};
    case Down::kMinusV:
      return {h1 - v, w1 - u};
    case Down::kPlusU:
      return {u, h1 - v};
    case Down::kMinusU:
      return {w1 - u, v};
  }
  return {v, u};
}

void Method2dParams::Check() const {
  if (!(crop_fraction > 0.0 && crop_fraction <= 1.0))
    throw std::invalid_argument("Method2dParams.crop_fraction must be in (0, 1]");
  if (!(depth_cutoff_fraction > 0.0 && depth_cutoff_fraction < 1.0))
    throw std::invalid_argument("Method2dParams.depth_cutoff_fraction must be in (0, 1)");
  if (!std::isfinite(breast_height_m))
    throw std::invalid_argument("Method2dParams.breast_height_m must be finite");
  for (double h : heights_m)
    if (!std::isfinite(h)) throw std::invalid_argument("Method2dParams.heights_m must be finite");
  if (centre_window_px < 0)
    throw std::invalid_argument("Method2dParams.centre_window_px must be >= 0");
  if (max_gap_px < 0) throw std::invalid_argument("Method2dParams.max_gap_px must be >= 0");
  if (min_run_px < 2) throw std::invalid_argument("Method2dParams.min_run_px must be >= 2");
  if (!(min_straightness_rows >= 0.0 && min_straightness_rows <= 1.0))
    throw std::invalid_argument("Method2dParams.min_straightness_rows must be in [0, 1]");
}

namespace {

/// The rows of one frame the 2D method measures: the view, the crop and the depth cutoff.
struct RowMeasurer {
  const UprightAccess& img;
  const UprightView& view;
  const Intrinsics& k;
  Cutoff cut;
  int c0 = 0, c1 = 0, centre_col = 0;
  const Method2dParams& p;
  Row2d At(int row) const {
    return MeasureRow(
        img, view, k, cut, row, c0, c1, centre_col, p.min_run_px, p.max_gap_px, p.reject_cut_runs);
  }
};

/// Camera-to-stem distance at breast height: the camera is aimed at the stem, so the depth
/// around the image centre is the stem's (the median of the window, else the nearest depth on
/// the middle row). NaN when the searched columns have none there.
double CentreDepth(const UprightAccess& img, const Method2dResult& out, int w, int rows) {
  const int c0 = out.crop_first_col, c1 = out.crop_last_col;
  std::vector<float> window;
  for (int r = std::max(0, out.middle_row - w); r <= std::min(rows - 1, out.middle_row + w); ++r)
    for (int c = std::max(c0, out.centre_col - w); c <= std::min(c1, out.centre_col + w); ++c)
      if (img.at(r, c) > 0.0f) window.push_back(img.at(r, c));
  if (window.empty()) {
    for (int d = 1; window.empty() && (out.centre_col - d >= c0 || out.centre_col + d <= c1); ++d)
      for (int c : {out.centre_col - d, out.centre_col + d})
        if (c >= c0 && c <= c1 && img.at(out.middle_row, c) > 0.0f) {
          window.push_back(img.at(out.middle_row, c));
          break;
        }
  }
  if (window.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
  return window[window.size() / 2];
}

/// Straightness (Eq. 2 of the ForSense paper): the centre line against the straight line
/// between the midpoints of the 0.3 and 2.7 m rows; MD at the depth of its row's edges.
void Straightness2d(const RowMeasurer& rows, const Method2dParams& p, Method2dResult* out) {
  const Section2d &bottom = out->sections[0], &top = out->sections[2];
  if (bottom.status != MeasureStatus::kOk || top.status != MeasureStatus::kOk) {
    out->straightness_status = bottom.status != MeasureStatus::kOk ? bottom.status : top.status;
    return;
  }
  const int r_a = std::min(bottom.row.row, top.row.row),
            r_b = std::max(bottom.row.row, top.row.row);
  const double m_a = r_a == bottom.row.row ? bottom.row.midpoint_col : top.row.midpoint_col;
  const double m_b = r_b == bottom.row.row ? bottom.row.midpoint_col : top.row.midpoint_col;
  double worst_px = -1.0;
  Row2d worst;
  for (int r = r_a; r <= r_b; ++r) {
    const Row2d row = rows.At(r);
    if (row.status != MeasureStatus::kOk) continue;
    ++out->num_centre_rows;
    out->centre_line.emplace_back(r, row.midpoint_col);
    out->edge_rows.emplace_back(r, row.first_col, row.last_col);
    const double line = r_b == r_a ? m_a : m_a + (m_b - m_a) * (r - r_a) / (r_b - r_a);
    const double dev = std::abs(row.midpoint_col - line);
    if (dev > worst_px) {
      worst_px = dev;
      worst = row;
    }
  }
  if (out->num_centre_rows < p.min_straightness_rows * (r_b - r_a + 1) || worst_px < 0.0) {
    out->straightness_status = MeasureStatus::kTooFewPoints;
    return;
  }
  const double z = 0.5 * (worst.left_edge_in_camera.z() + worst.right_edge_in_camera.z());
  out->md_m = worst_px * z / rows.view.HorizontalFocalPx(rows.k);
  out->dmd_cm = worst.diameter_cm;
  out->md_row = worst.row;
  out->straightness = 1.0 - out->md_m / (0.01 * out->dmd_cm);  // Eq. 2 of the ForSense paper
  out->straightness_status = MeasureStatus::kOk;
}

/// The frame's one-line explanation: why breast height is not ok, and the heights measured on
/// runs that reach the edge of the searched columns.
std::string Detail2d(const Method2dResult& out) {
  const Section2d& dbh = out.sections[1];
  std::string detail, cut_heights;
  for (const Section2d& s : out.sections)
    if (s.status == MeasureStatus::kOk && s.row.cut_by_crop) {
      char h[16];
      std::snprintf(h, sizeof(h), "%.1f m", s.height_m);
      cut_heights += (cut_heights.empty() ? "" : ", ") + std::string(h);
    }
  if (dbh.status == MeasureStatus::kStemCutByEdge)
    detail = "the stem run reaches the edge of the searched columns";
  else if (dbh.status == MeasureStatus::kHeightOutOfView)
    detail = "breast height is outside the image";
  else if (dbh.status != MeasureStatus::kOk)
    detail = "no usable stem run at breast height";
  if (!cut_heights.empty())
    detail += (detail.empty() ? "" : "; ") +
              ("measured runs reaching the edge of the searched columns at " + cut_heights);
  return detail;
}

}  // namespace

Method2dResult MeasureFrame2d(const DepthImage& depth,
                              const Intrinsics& k,
                              const std::optional<Eigen::Vector3d>& gravity,
                              const Method2dParams& p) {
  const auto start = std::chrono::steady_clock::now();
  p.Check();
  k.Check();
  if (depth.width_px != k.width_px || depth.height_px != k.height_px)
    throw std::invalid_argument("MeasureFrame2d: depth image and intrinsics differ in size");
  Method2dResult out;
  out.view = UprightView::Choose(gravity, depth.width_px, depth.height_px);
  const UprightView& view = out.view;
  const UprightAccess img(depth, view);
  const int rows = view.rows(), cols = view.cols();
  const int crop_px = std::max(1, static_cast<int>(std::lround(cols * p.crop_fraction)));
  out.crop_first_col = (cols - crop_px) / 2;
  out.crop_last_col = out.crop_first_col + crop_px - 1;
  out.middle_row = rows / 2;
  out.centre_col = std::clamp(cols / 2, out.crop_first_col, out.crop_last_col);
  auto finish = [&](MeasureStatus status, std::string detail) {
    out.status = status;
    out.status_detail = std::move(detail);
    out.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return out;
  };
  for (size_t i = 0; i < 3; ++i) out.sections[i].height_m = p.heights_m[i];

  const double centre_depth = CentreDepth(img, out, p.centre_window_px, rows);
  if (!std::isfinite(centre_depth))
    return finish(MeasureStatus::kNoTrunk, "no depth on the middle row of the searched columns");
  out.stem_distance_m = centre_depth;
  // Dynamic depth cutoff: +/- 25% of the camera-to-stem distance (the ForSense paper).
  Cutoff cut;
  cut.near_m = static_cast<float>(out.stem_distance_m * (1.0 - p.depth_cutoff_fraction));
  cut.far_m = static_cast<float>(out.stem_distance_m * (1.0 + p.depth_cutoff_fraction));
  out.cutoff_near_m = cut.near_m;
  out.cutoff_far_m = cut.far_m;
  const RowMeasurer measure{
      img, view, k, cut, out.crop_first_col, out.crop_last_col, out.centre_col, p};

  // The middle row is breast height; its mean stem depth gives metres per pixel row.
  const Row2d middle = measure.At(out.middle_row);
  if (middle.status == MeasureStatus::kTooFewPoints && middle.first_col < 0)
    return finish(MeasureStatus::kNoTrunk, "no stem run on the middle row");
  if (middle.first_col < 0 || !(middle.mean_depth_m > 0.0))
    return finish(MeasureStatus::kTooFewPoints, "the middle row's stem run is too short");
  out.metres_per_px = middle.mean_depth_m / view.VerticalFocalPx(k);
  for (size_t i = 0; i < 3; ++i) {
    Section2d& s = out.sections[i];
    const int row =
        out.middle_row +
        static_cast<int>(std::lround((p.breast_height_m - s.height_m) / out.metres_per_px));
    s.row.row = row;
    if (row < 0 || row >= rows) {
      s.status = MeasureStatus::kHeightOutOfView;
      continue;
    }
    s.row = row == out.middle_row ? middle : measure.At(row);
    s.status = s.row.status;
  }
  Straightness2d(measure, p, &out);
  return finish(out.sections[1].status, Detail2d(out));
}

}  // namespace forsense3d
