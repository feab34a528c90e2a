// Both directions of `forsense3d measure`'s outputs: frames.csv, trees.csv, profiles.csv,
// logs.csv and results.json
// (the rows, the parameters and the software version), side by side.
#pragma once

#include <string>
#include <vector>

#include "forsense3d/results/results.hpp"

namespace forsense3d {

/// frames.csv: a header line, then one line per frame row.
std::string FramesCsv(const std::vector<FrameRow>& frames);
/// trees.csv: a header line, then one line per tree row.
std::string TreesCsv(const std::vector<TreeRow>& trees);
/// profiles.csv: a header line, then one line per profile row (docs/outputs.md).
std::string ProfilesCsv(const std::vector<ProfileRow>& rows);
/// logs.csv: a header line, then one line per log.
std::string LogsCsv(const std::vector<LogRow>& rows);
/// survey.csv (measure --all-trees): a header line, then the plot ("all") and each planted
/// row: stems, stems with a DBH, forked stems and forked trees, spacing, gaps (count, and their
/// positions "x y z" joined by ';'), basal area, QMD, and per hectare where the area is given
/// (the plot's line).
std::string SurveyCsv(const SurveyStats& survey);
/// Read back, likewise (CaptureError naming the file and line when malformed).
std::vector<ProfileRow> ReadProfilesCsv(const std::string& path);
std::vector<LogRow> ReadLogsCsv(const std::string& path);

/// results.json: the capture's path, the software version, the parameters (`parameters_json`,
/// the measuring options as JSON text: OptionsToJson, walkby/measure_capture.hpp) and every
/// row.
std::string ResultsJsonText(const std::string& capture_path,
                            const CaptureMeasurement& m,
                            const std::string& parameters_json);

/// Writes DIR/frames.csv, DIR/trees.csv, DIR/profiles.csv, DIR/logs.csv, DIR/results.json and
/// each tree's DIR/stem_<tree id>.ply (and a survey's survey.csv and trees.gpkg), all written
/// whole before any enters DIR. Throws std::runtime_error naming the file on failure.
void WriteMeasurementFiles(const std::string& dir,
                           const std::string& capture_path,
                           const CaptureMeasurement& m,
                           const std::string& parameters_json);

/// Reads frames.csv back (the columns it has; the rest keep their defaults). Throws
/// CaptureError naming the file and line when it is unreadable or malformed.
std::vector<FrameRow> ReadFramesCsv(const std::string& path);
/// Reads trees.csv back, likewise.
std::vector<TreeRow> ReadTreesCsv(const std::string& path);
/// The same from CSV text (a database's trees, ResultsDb::TableCsv); errors name `source`.
std::vector<TreeRow> ParseTreesCsv(const std::string& text, const std::string& source);
/// Reads an earlier `measure` output's results.json back. `capture_path` receives the capture
/// it names. Throws CaptureError naming the file when it is unreadable or malformed.
CaptureMeasurement ReadMeasurementResults(const std::string& results_json_path,
                                          std::string* capture_path);

}  // namespace forsense3d
