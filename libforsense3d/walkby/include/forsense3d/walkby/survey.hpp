// A walk-by survey's trees as a whole: rows, gaps, plot statistics, tags and geographic
// positions (`forsense3d measure --all-trees`), and its score against a synthetic truth.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "forsense3d/core/camera.hpp"
#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/truth.hpp"
#include "forsense3d/results/results.hpp"

namespace forsense3d {

/// Where the trees' position frame lies on the Earth: the latitude and longitude of its
/// origin, and the compass bearing (degrees clockwise from north) of its first horizontal axis
/// (the world x axis projected on the horizontal; for a y-up frame such as ARKit's, its x).
struct GeoReference {
  double origin_latitude_deg = 0.0, origin_longitude_deg = 0.0;
  double heading_deg = 0.0;
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

struct SurveyParams {
  /// Trees whose positions lie within this across the walking direction of the row's line
  /// belong to one row, metres.
  double row_width_m = 1.2;
  /// A gap in a row: two neighbours farther apart than this many times the row's median
  /// spacing; the missing trees stand at the spacing between them.
  double gap_factor = 1.6;
  double area_ha = std::numeric_limits<double>::quiet_NaN();  ///< the plot's area, when given
  void Check() const;  ///< throws std::invalid_argument naming the bad field
};

/// The point-cloud trees with a position (TreeRow::position_m, in a frame whose vertical is
/// `up_in_world`) grouped into rows parallel to the walking direction (the principal direction
/// of the positions; rows numbered from its right-hand side), each row's spacing and gaps, and
/// the plot's statistics. The trees' `row` field is set. A tree's DBH is its outline reading where
/// it has one, else its per-frame value.
SurveyStats ComputeSurveyStats(std::vector<TreeRow>& trees,
                               const Eigen::Vector3d& up_in_world,
                               const SurveyParams& params = {});

/// Each placed tree's latitude and longitude from its position (a local tangent plane: metres
/// north and east on a sphere of the WGS 84 mean radius; good to centimetres over a plot).
void GeoReferenceTrees(std::vector<TreeRow>& trees,
                       const Eigen::Vector3d& up_in_world,
                       const GeoReference& geo);

/// A rigid motion of the plane: a turn by angle_rad, then a shift.
struct Rigid2d {
  double angle_rad = 0.0;
  Eigen::Vector2d shift_m = Eigen::Vector2d::Zero();
  double rms_m = 0.0;  ///< the pairs' residual after the fit
  Eigen::Matrix2d Rotation() const {
    Eigen::Matrix2d r;
    r << std::cos(angle_rad), -std::sin(angle_rad), std::sin(angle_rad), std::cos(angle_rad);
    return r;
  }
  Eigen::Vector2d Apply(const Eigen::Vector2d& p) const { return Rotation() * p + shift_m; }
};
/// The rigid motion carrying `from` onto `to` (pairs by index) in the least-squares sense
/// (2D Kabsch: the turn from the pairs' centred cross and dot products).
Rigid2d FitRigid2d(const std::vector<Eigen::Vector2d>& from,
                   const std::vector<Eigen::Vector2d>& to);

/// (GpsFix, one fix of a GPS track on the recording's clock, is io/capture.hpp's.)

/// A GPS track from CSV text: a header naming `timestamp_s`, `latitude_deg` and
/// `longitude_deg` (other columns ignored), a fix per record. Throws std::invalid_argument
/// naming the record that cannot be read (the header is record 1; empty lines are skipped).
std::vector<GpsFix> ParseGpsTrack(const std::string& csv_text);

/// The GeoReference that best places the camera's path on a GPS track: each fix within the
/// recording's time span is paired with the camera's position then (interpolated between the
/// frames' poses), and the rotation about the vertical and the shift that carry the positions
/// onto the fixes (metres east and north of the first fix) are fitted by least squares (2D
/// Kabsch). Needs 3 fixes or more spread over 5 m or more of the path; null otherwise, with
/// `why` saying what is missing.
struct GpsFit {
  GeoReference geo;
  int fixes_used = 0;
  double rms_m = 0.0;  ///< the fixes' horizontal residual after the fit
};
/// `camera_track`: (timestamp_s, camera position in the trees' position frame) in time order.
std::optional<GpsFit> FitGeoReferenceToGps(
    const std::vector<GpsFix>& track,
    const std::vector<std::pair<double, Eigen::Vector3d>>& camera_track,
    const Eigen::Vector3d& up_in_world,
    std::string* why = nullptr);

/// Tags for the survey's trees (TreeRow::tag). Either a list in walking order (one tag per
/// line: the k-th placed tree gets the k-th tag), or a CSV with a header naming `tag`, `x_m`
/// and `y_m` (positions in the trees' frame, metres): each tree takes the nearest tag within
/// `radius_m`. Returns warnings (counts that differ, trees without a tag, tags used twice).
std::vector<std::string> ApplyTags(std::vector<TreeRow>& trees,
                                   const std::string& tags_text,
                                   double radius_m = 1.0);

}  // namespace forsense3d
