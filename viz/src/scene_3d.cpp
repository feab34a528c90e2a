// scene_3d.png: the cloud by class, the ground patch, the trunk axis, the stripes and their
// centre points, the breast-height band, the circles at the three heights, and the stem form:
// the smoothed 3D centre line, the straight line from 0.3 to 2.7 m and the MD point
// (VTK, offscreen).
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkPlaneSource.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "forsense3d/lifting/lifting.hpp"
#include "forsense3d/measure/section_arc.hpp"
#include "forsense3d/viz/frame_pictures.hpp"
#include "vtk_util.hpp"

namespace forsense3d::viz {
namespace {

constexpr unsigned char kAxis[3] = {20, 20, 20};
constexpr unsigned char kStripe[3] = {0, 170, 230};
constexpr unsigned char kCentrePoint[3] = {255, 210, 0};
constexpr unsigned char kBand[3] = {120, 200, 255};
constexpr unsigned char kChordCircle[3] = {220, 30, 30};
constexpr unsigned char kFitCircle[3] = {40, 70, 230};
constexpr unsigned char kText[3] = {20, 20, 20};

vtkSmartPointer<vtkActor> PointsActor(const std::vector<Eigen::Vector3f>& pts,
                                      const std::vector<const unsigned char*>& colours,
                                      double size_px) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> verts;
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetName("rgb");
  for (size_t i = 0; i < pts.size(); ++i) {
    const vtkIdType id = points->InsertNextPoint(pts[i].x(), pts[i].y(), pts[i].z());
    verts->InsertNextCell(1, &id);
    rgb->InsertNextTypedTuple(colours[i]);
  }
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetVerts(verts);
  data->GetPointData()->SetScalars(rgb);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  mapper->SetColorModeToDirectScalars();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(static_cast<float>(size_px));
  actor->GetProperty()->LightingOff();
  return actor;
}

Eigen::Vector2d ToPixel(vtkRenderer* r, const Eigen::Vector3d& p, int height_px) {
  r->SetWorldPoint(p.x(), p.y(), p.z(), 1.0);
  r->WorldToDisplay();
  double d[3];
  r->GetDisplayPoint(d);
  return {d[0], height_px - 1 - d[1]};
}

/// The frame's trunk and ground masks, where they are of the cloud's size.
struct SceneMasks {
  const std::vector<uint8_t>* trunk = nullptr;
  const std::vector<uint8_t>* ground = nullptr;
};

SceneMasks MasksOf(const FrameMeasurement& m, const OrganisedCloud& cloud) {
  const size_t n = cloud.points_in_camera.size();
  SceneMasks masks;
  if (m.trunk.mask.data.size() == n) masks.trunk = &m.trunk.mask.data;
  if (m.ground_region.mask.data.size() == n) masks.ground = &m.ground_region.mask.data;
  return masks;
}

/// What to look at: the breast-height section centre, else the trunk's middle, else the view's.
Eigen::Vector3d FocusOf(const FrameMeasurement& m,
                        const OrganisedCloud& cloud,
                        const SceneMasks& masks) {
  const Eigen::Vector3d centre = m.breast_height().centre_in_camera;
  if (centre.z() > 0.0) return centre;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t i = 0; i < cloud.points_in_camera.size(); ++i)
    if (masks.trunk && (*masks.trunk)[i] &&
        cloud.points_in_camera[i].z() == cloud.points_in_camera[i].z()) {
      sum += cloud.points_in_camera[i].cast<double>();
      ++n;
    }
  return n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d(0, 0, 2);
}

/// The cloud by class: trunk and ground points, and other points up to a little beyond the
/// stem (at most about 250,000 points). `*num_points`: how many are drawn.
vtkSmartPointer<vtkActor> CloudActor(const OrganisedCloud& cloud,
                                     const SceneMasks& masks,
                                     double focus_dist,
                                     int* num_points) {
  std::vector<Eigen::Vector3f> pts;
  std::vector<const unsigned char*> colours;
  const size_t n_all = cloud.points_in_camera.size();
  const size_t stride = std::max<size_t>(1, n_all / 250000);
  for (size_t i = 0; i < n_all; i += stride) {
    const Eigen::Vector3f& p = cloud.points_in_camera[i];
    if (!(p.z() == p.z())) continue;
    const bool is_trunk = masks.trunk && (*masks.trunk)[i];
    const bool is_ground = masks.ground && (*masks.ground)[i];
    if (!is_trunk && !is_ground && p.norm() > 1.6 * focus_dist + 1.5) continue;
    pts.push_back(p);
    colours.push_back(is_trunk ? Palette::kTrunk : is_ground ? Palette::kGround : Palette::kOther);
  }
  if (num_points) *num_points = static_cast<int>(pts.size());
  return PointsActor(pts, colours, 2.0);
}

/// The ground patch, centred below the stem; its centre.
Eigen::Vector3d AddGroundPatch(vtkRenderer* renderer,
                               const Plane& pl,
                               const Eigen::Vector3d& focus,
                               double patch_m) {
  const Eigen::Vector3d n = pl.normal_up.normalized();
  const Eigen::Vector3d patch_centre = focus - pl.Height(focus) * n;
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  const double h = 0.5 * patch_m;
  const Eigen::Vector3d o = patch_centre - h * e1 - h * e2, p1 = o + 2 * h * e1,
                        p2 = o + 2 * h * e2;
  vtkNew<vtkPlaneSource> plane;
  plane->SetOrigin(o.x(), o.y(), o.z());
  plane->SetPoint1(p1.x(), p1.y(), p1.z());
  plane->SetPoint2(p2.x(), p2.y(), p2.z());
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(plane->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(
      Palette::kPlane[0] / 255.0, Palette::kPlane[1] / 255.0, Palette::kPlane[2] / 255.0);
  actor->GetProperty()->SetOpacity(0.35);
  actor->GetProperty()->LightingOff();
  renderer->AddActor(actor);
  return patch_centre;
}

/// The trunk axis from the ground to 3.2 m, through the breast-height centre, the stripe lines
/// and their centre points.
void AddAxisAndStripes(vtkRenderer* renderer,
                       const FrameMeasurement& m,
                       const Eigen::Vector3d& focus,
                       bool have_plane) {
  const Eigen::Vector3d a = m.orientation.axis_in_camera.normalized();
  double t0 = -1.4;
  if (have_plane && std::abs(m.ground.plane.normal_up.dot(a)) > 1e-6)
    t0 = -m.ground.plane.Height(focus) / m.ground.plane.normal_up.dot(a);
  renderer->AddActor(
      detail::PolylineActor({focus + t0 * a, focus + (t0 + 3.2) * a}, false, kAxis, 3.0));
  for (const StripeLine& s : m.orientation.stripes) {
    if (s.num_points == 0) continue;
    renderer->AddActor(detail::PolylineActor({s.point_in_camera - 0.1 * s.direction_in_camera,
                                              s.point_in_camera + 0.1 * s.direction_in_camera},
                                             false,
                                             kStripe,
                                             s.used ? 6.0 : 3.0));
  }
  std::vector<Eigen::Vector3f> cps;
  std::vector<const unsigned char*> cpc;
  for (const Eigen::Vector3d& c : m.orientation.centre_points_in_camera) {
    cps.push_back(c.cast<float>());
    cpc.push_back(kCentrePoint);
  }
  if (!cps.empty()) renderer->AddActor(PointsActor(cps, cpc, 6.0));
}

/// The circles at each height (chord + LUT, and the circle fit) and the breast-height band.
void AddSections(vtkRenderer* renderer, const FrameMeasurement& m) {
  for (size_t i = 0; i < m.sections.size(); ++i) {
    const SectionResult& s = m.sections[i];
    if (!(s.centre_in_camera.z() > 0.0) || !(s.diameter_m() > 0.0)) continue;
    const Eigen::Vector3d a = s.axis_in_camera.normalized();
    const double r = 0.5 * s.diameter_m();
    renderer->AddActor(detail::PolylineActor(
        detail::CirclePoints(s.centre_in_camera, a, r), true, kChordCircle, 3.0));
    // A circle fit that ran away (kilometres across, on an arc that is not one) is left out:
    // drawn, it would set the view's depth range and hide everything else.
    double x0 = HUGE_VAL, x1 = -HUGE_VAL, z0 = HUGE_VAL, z1 = -HUGE_VAL;
    for (const Eigen::Vector2d& q : s.arc.points_in_section_m)
      x0 = std::min(x0, q.x()), x1 = std::max(x1, q.x()), z0 = std::min(z0, q.y()),
      z1 = std::max(z1, q.y());
    const double extent_m = s.arc.points_in_section_m.empty() ? 0.0 : std::max(x1 - x0, z1 - z0);
    if (s.circle.converged && s.circle.diameter_m < 3.0 * extent_m + 0.1)
      renderer->AddActor(detail::PolylineActor(
          detail::CirclePoints(s.circle_centre_in_camera, a, 0.5 * s.circle.diameter_m),
          true,
          kFitCircle,
          2.0));
    if (i == 1)
      for (double side : {-1.0, 1.0})
        renderer->AddActor(detail::PolylineActor(
            detail::CirclePoints(
                s.centre_in_camera + side * s.arc.band_half_height_m * a, a, r + 0.01),
            true,
            kBand,
            1.5));
  }
}

/// The stem form: the smoothed centre line (stem frame, turned back into the camera's), the
/// straight line between its ends, and MD from its point to its foot on that line. MD's point
/// and foot, or NaN where there is none.
std::pair<Eigen::Vector3d, Eigen::Vector3d> AddStemForm(vtkRenderer* overlay,
                                                        const FrameMeasurement& m) {
  Eigen::Vector3d md_point = Eigen::Vector3d::Constant(NAN), md_foot = md_point;
  const StemForm& form = m.form;
  if (form.status != MeasureStatus::kOk || form.centre_line_in_stem.size() < 2)
    return {md_point, md_foot};
  const Eigen::Matrix3d camera_from_stem =
      StemFrame::FromAxis(m.orientation.axis_in_camera).stem_from_camera.transpose();
  std::vector<Eigen::Vector3d> line;
  for (const Eigen::Vector3d& c : form.centre_line_in_stem) line.push_back(camera_from_stem * c);
  overlay->AddActor(
      detail::PolylineActor({line.front(), line.back()}, false, Palette::kStraight, 2.0));
  overlay->AddActor(detail::PolylineActor(line, false, Palette::kCentreLine3d, 3.0));
  if (form.md_index >= 0 && form.md_index < static_cast<int>(line.size())) {
    md_point = line[static_cast<size_t>(form.md_index)];
    const Eigen::Vector3d dir = (line.back() - line.front()).normalized();
    md_foot = line.front() + (md_point - line.front()).dot(dir) * dir;
    overlay->AddActor(
        detail::PolylineActor({md_point, md_foot}, false, Palette::kMaxDeviation, 4.0));
    overlay->AddActor(PointsActor({md_point.cast<float>()}, {Palette::kMaxDeviation}, 12.0));
  }
  return {md_point, md_foot};
}

/// Text: what the picture shows and the values.
void AddCaptions(vtkRenderer* renderer,
                 const FrameView& view,
                 const FrameMeasurement& m,
                 const FramePicturesParams& params) {
  char line[256];
  std::snprintf(line, sizeof(line), "frame %s: %s", view.name.c_str(), ToString(m.status));
  renderer->AddActor2D(detail::TextActor(line, 12, params.scene_height_px - 34, 22, kText));
  std::string values;
  for (const SectionResult& s : m.sections) {
    char v[96];
    if (s.status == MeasureStatus::kOk)
      std::snprintf(v,
                    sizeof(v),
                    "D%.1f %.1f cm (circle %.1f)   ",
                    s.height_m,
                    100.0 * s.diameter_m(),
                    100.0 * s.circle.diameter_m);
    else
      std::snprintf(v, sizeof(v), "D%.1f %s   ", s.height_m, ToString(s.status));
    values += v;
  }
  renderer->AddActor2D(detail::TextActor(values, 12, params.scene_height_px - 62, 18, kText));
  const StemForm& form = m.form;
  if (form.status == MeasureStatus::kOk) {
    std::snprintf(line,
                  sizeof(line),
                  "straightness (3D) %.3f: MD %.2f cm at %.2f m, sweep %.2f cm/m %s",
                  form.straightness,
                  100.0 * form.max_sagitta_m,
                  form.md_height_m,
                  form.sweep_cm_per_m,
                  ToString(form.sweep_direction));
    renderer->AddActor2D(detail::TextActor(line, 12, params.scene_height_px - 88, 18, kText));
  }
  static const char* const kLegend[3] = {
      "points: trunk (brown), ground (green), other (grey); fitted ground plane (pale green); "
      "trunk axis (black)",
      "stripe lines (blue) and centre points (yellow); circles: chord+LUT (red), circle fit "
      "(blue); breast-height band (light blue)",
      "3D centre line, smoothed (dark), straight line 0.3-2.7 m (magenta), MD (red point and "
      "segment); profile.png shows the offsets enlarged"};
  for (int k = 0; k < 3; ++k)
    renderer->AddActor2D(detail::TextActor(kLegend[k], 12, 56 - 22 * k, 15, kText));
}

/// The camera: beside the sensor, turned 40 degrees about the vertical around the stem and
/// raised, so that the depth of the arc shows; far enough for the 0-3 m of stem the picture
/// explains to fit in the view angle.
void PlaceCamera(vtkRenderer* renderer, const Eigen::Vector3d& focus, const Eigen::Vector3d& up) {
  vtkCamera* cam = renderer->GetActiveCamera();
  Eigen::Vector3d back = -focus - (-focus).dot(up) * up;  // horizontal, stem to sensor
  if (back.norm() < 1e-6) back = up.unitOrthogonal();
  const double reach = std::max(1.3 * focus.norm(), 4.5);
  const Eigen::Vector3d look_at = focus + 0.1 * up;
  const Eigen::Vector3d eye =
      look_at + Eigen::AngleAxisd(40.0 * M_PI / 180.0, up) * back.normalized() * reach +
      0.3 * reach * up;
  cam->SetFocalPoint(look_at.x(), look_at.y(), look_at.z());
  cam->SetPosition(eye.x(), eye.y(), eye.z());
  cam->SetViewUp(up.x(), up.y(), up.z());
  cam->SetViewAngle(45.0);
  renderer->ResetCameraClippingRange();
}

}  // namespace

void WriteScene3dPng(const FrameView& view,
                     const std::string& path,
                     const FramePicturesParams& params,
                     SceneAnchors* anchors,
                     int* num_points) {
  if (!view.lifted || !view.measurement_3d)
    throw std::invalid_argument("WriteScene3dPng: needs the lifted frame and the 3D measurement");
  const FrameMeasurement& m = *view.measurement_3d;
  const OrganisedCloud& cloud = view.lifted->cloud;
  const Eigen::Vector3d up = -m.gravity.down_in_camera.normalized();
  const SceneMasks masks = MasksOf(m, cloud);
  const Eigen::Vector3d focus = FocusOf(m, cloud, masks);

  vtkNew<vtkRenderer> renderer;
  renderer->SetBackground(1.0, 1.0, 1.0);
  renderer->AddActor(CloudActor(cloud, masks, focus.norm(), num_points));
  const bool have_plane = m.ground.status == MeasureStatus::kOk;
  const Eigen::Vector3d patch_centre =
      have_plane ? AddGroundPatch(renderer, m.ground.plane, focus, params.ground_patch_m)
                 : Eigen::Vector3d::Constant(NAN);
  const bool have_axis = m.orientation.status == MeasureStatus::kOk;
  if (have_axis) AddAxisAndStripes(renderer, m, focus, have_plane);
  AddSections(renderer, m);
  // The stem form is drawn in a layer over the cloud: the centre line runs inside the stem,
  // behind its points.
  vtkNew<vtkRenderer> overlay;
  overlay->SetLayer(1);
  std::pair<Eigen::Vector3d, Eigen::Vector3d> md = {Eigen::Vector3d::Constant(NAN),
                                                    Eigen::Vector3d::Constant(NAN)};
  if (have_axis) md = AddStemForm(overlay, m);
  AddCaptions(renderer, view, m, params);
  PlaceCamera(renderer, focus, up);
  overlay->SetActiveCamera(renderer->GetActiveCamera());

  vtkNew<vtkRenderWindow> window;
  window->SetNumberOfLayers(2);
  window->SetOffScreenRendering(1);
  window->SetSize(params.scene_width_px, params.scene_height_px);
  window->AddRenderer(renderer);
  window->AddRenderer(overlay);
  window->Render();
  if (anchors) {
    anchors->breast_height_centre_px = ToPixel(renderer, focus, params.scene_height_px);
    if (have_plane)
      anchors->ground_patch_centre_px = ToPixel(renderer, patch_centre, params.scene_height_px);
    if (md.first.z() == md.first.z()) {
      anchors->md_point_px = ToPixel(renderer, md.first, params.scene_height_px);
      anchors->md_foot_px = ToPixel(renderer, md.second, params.scene_height_px);
    }
  }
  detail::WriteWindowPng(window, path);
}

}  // namespace forsense3d::viz
