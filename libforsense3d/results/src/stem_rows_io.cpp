// profiles.csv and logs.csv: their column tables (pipeline/column_table.hpp).
#include <string>
#include <vector>

#include "column_table.hpp"
#include "forsense3d/results/results_io.hpp"

namespace forsense3d {
namespace {

using detail::Column;
using detail::NumberColumn;
using detail::TextColumn;

std::vector<Column<ProfileRow>> ProfileColumns() {
  using R = ProfileRow;
  std::vector<Column<R>> cols = {TextColumn<R>("tree_id", &R::tree_id),
                                 TextColumn<R>("frame", &R::frame),
                                 detail::EnumColumn<R>("method", &R::method, ParseMethod),
                                 NumberColumn<R>("height_m", &R::height_m, 4),
                                 detail::EnumColumn<R>("status", &R::status, ParseMeasureStatus),
                                 NumberColumn<R>("diameter_cm", &R::diameter_cm, 4)};
  static const char* const kCamera[3] = {
      "centre_x_camera_m", "centre_y_camera_m", "centre_z_camera_m"};
  static const char* const kStem[3] = {"centre_x_stem_m", "centre_y_stem_m", "centre_z_stem_m"};
  static const char* const kWorld[3] = {"centre_x_world_m", "centre_y_world_m", "centre_z_world_m"};
  detail::AddVectorColumns<R>(cols, kCamera, &R::centre_in_camera_m, 6);
  detail::AddVectorColumns<R>(cols, kStem, &R::centre_in_stem_m, 6);
  detail::AddVectorColumns<R>(cols, kWorld, &R::centre_in_world_m, 6);
  cols.push_back(NumberColumn<R>("centre_se_world_cm", &R::centre_se_world_cm, 3));
  cols.push_back(NumberColumn<R>("centre_se_across_cm", &R::centre_se_across_cm, 3));
  cols.push_back(NumberColumn<R>("centre_se_towards_cm", &R::centre_se_towards_cm, 3));
  cols.push_back(NumberColumn<R>("diameter_se_cm", &R::diameter_se_cm, 3));
  cols.push_back(detail::IntColumn<R>("n_frames", &R::n_frames));
  return cols;
}

std::vector<Column<LogRow>> LogColumns() {
  using R = LogRow;
  return {TextColumn<R>("tree_id", &R::tree_id),
          TextColumn<R>("frame", &R::frame),
          detail::EnumColumn<R>("plan", &R::plan, ParseLogPlan),
          detail::IntColumn<R>("log", &R::log),
          TextColumn<R>("product", &R::product),
          NumberColumn<R>("from_m", &R::from_m, 4),
          NumberColumn<R>("to_m", &R::to_m, 4),
          NumberColumn<R>("cut_m", &R::cut_m, 4),
          NumberColumn<R>("length_m", &R::length_m, 4),
          NumberColumn<R>("small_end_diameter_cm", &R::small_end_diameter_cm, 4),
          NumberColumn<R>("volume_m3", &R::volume_m3, 6),
          NumberColumn<R>("sweep_cm_per_m", &R::sweep_cm_per_m, 3),
          NumberColumn<R>("straightness", &R::straightness, 4),
          NumberColumn<R>("value", &R::value, 5)};
}

}  // namespace

std::string ProfilesCsv(const std::vector<ProfileRow>& rows) {
  return detail::WriteCsv(ProfileColumns(), rows);
}
std::string LogsCsv(const std::vector<LogRow>& rows) {
  return detail::WriteCsv(LogColumns(), rows);
}
detail::CellTable detail::ProfilesCells(const std::vector<ProfileRow>& rows) {
  return Cells(ProfileColumns(), rows);
}
detail::CellTable detail::LogsCells(const std::vector<LogRow>& rows) {
  return Cells(LogColumns(), rows);
}
std::vector<ProfileRow> ReadProfilesCsv(const std::string& path) {
  return detail::ReadCsv(ProfileColumns(), path);
}
std::vector<LogRow> ReadLogsCsv(const std::string& path) {
  return detail::ReadCsv(LogColumns(), path);
}

}  // namespace forsense3d
