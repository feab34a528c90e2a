#include "forsense3d/results/results_db.hpp"

#include <sqlite3.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <set>

#include "column_table.hpp"
#include "forsense3d/core/version.hpp"
#include "forsense3d/results/results_io.hpp"

namespace forsense3d {
namespace {

/// 2: the measurement tables' columns are typed (TEXT, REAL, INTEGER) and their values bound
/// as such; 1 had untyped columns and numbers parsed from the CSV text.
constexpr int kSchemaVersion = 2;

/// The recordings table's columns for what a recording says of its device (its `sensor`
/// text and the RealSense SDK's device records), NULL where it says nothing.
constexpr const char* kDeviceColumns[] = {
    "sensor", "device_name", "device_serial_number", "device_firmware_version"};

/// The measurement tables and the CSV each mirrors: its columns and their SQL types.
struct RowTable {
  const char* name;
  detail::CellTable (*columns)();
};
detail::CellTable FramesColumns() { return detail::FramesCells({}); }
detail::CellTable TreesColumns() { return detail::TreesCells({}); }
detail::CellTable ProfilesColumns() { return detail::ProfilesCells({}); }
detail::CellTable LogsColumns() { return detail::LogsCells({}); }
detail::CellTable SurveyColumns() { return detail::SurveyCells({}); }
const RowTable kRowTables[] = {{"measurements", FramesColumns},
                               {"trees", TreesColumns},
                               {"profiles", ProfilesColumns},
                               {"logs", LogsColumns},
                               {"survey", SurveyColumns}};

std::string Quoted(const std::string& name) { return "\"" + name + "\""; }

/// A column's unit from its name's suffix.
std::string UnitOf(const std::string& column) {
  auto ends = [&](const char* s) {
    const std::string t(s);
    return column.size() > t.size() && column.compare(column.size() - t.size(), t.size(), t) == 0;
  };
  if (ends("_m2_per_ha")) return "m2/ha";
  if (ends("_per_ha")) return "1/ha";
  if (ends("_ha")) return "ha";
  if (ends("_m2")) return "m2";
  if (ends("_cm")) return "cm";
  if (ends("_m3")) return "m3";
  if (ends("_cm_per_m")) return "cm/m";
  if (ends("_m")) return "m";
  if (ends("_deg")) return "degree";
  if (ends("_px")) return "pixel";
  if (ends("_ms")) return "ms";
  if (ends("_s")) return "s";
  return "";
}

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

void ResultsDbParams::Check() const {
  if (busy_timeout_ms < 0)
    throw std::invalid_argument("ResultsDbParams: busy_timeout_ms must be >= 0");
}

struct ResultsDb::Impl {
  std::string path;
  sqlite3* db = nullptr;
  sqlite3_int64 open_recording = 0;           ///< BeginRecording's recording id until its commit
  std::array<int64_t, 4> counts{};            ///< its measurements, trees, profiles and logs so far
  const Capture* open_capture = nullptr;      ///< its capture, whose gravity the commit writes
  std::vector<sqlite3_int64> open_frame_ids;  ///< its frames' rows, in frame order

  ~Impl() {
    if (db) sqlite3_close(db);
  }

  [[noreturn]] void Fail(const std::string& what, int rc) const {
    std::string why = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    const int primary = rc & 0xff;
    if (primary == SQLITE_BUSY || primary == SQLITE_LOCKED)
      why += " (another process holds the database: retry when it is done)";
    else if (primary == SQLITE_READONLY)
      why += " (the file or its folder is read-only)";
    else if (primary == SQLITE_FULL)
      why += " (the disk is full)";
    else if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT)
      why += " (not a readable SQLite database)";
    throw DbError(path + ": " + what + ": " + why);
  }

  void Exec(const std::string& sql, const char* what) {
    char* err = nullptr;
    const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
    if (err) sqlite3_free(err);
    if (rc != SQLITE_OK) Fail(what, rc);
  }

  /// One prepared statement, finalised on scope exit.
  struct Stmt {
    sqlite3_stmt* s = nullptr;
    ~Stmt() {
      if (s) sqlite3_finalize(s);
    }
  };
  void Prepare(const std::string& sql, Stmt* st, const char* what) const {
    const int rc = sqlite3_prepare_v2(db, sql.c_str(), -1, &st->s, nullptr);
    if (rc != SQLITE_OK) Fail(what, rc);
  }
  /// Steps `st` through its rows, `row()` on each; a step that ends in an error (a damaged
  /// file, an interrupt) throws rather than reading as the end of the rows.
  template <typename Row>
  void EachRow(Stmt& st, const char* what, Row&& row) const {
    int rc = 0;
    while ((rc = sqlite3_step(st.s)) == SQLITE_ROW) row();
    if (rc != SQLITE_DONE) Fail(what, rc);
  }
  /// Column `k` as text; "" where it is NULL.
  static std::string Text(Stmt& st, int k) {
    const unsigned char* t = sqlite3_column_text(st.s, k);
    return t ? reinterpret_cast<const char*>(t) : std::string();
  }
  void Step(Stmt& st, const char* what) const {
    const int rc = sqlite3_step(st.s);
    if (rc != SQLITE_DONE && rc != SQLITE_ROW) Fail(what, rc);
    sqlite3_reset(st.s);
    sqlite3_clear_bindings(st.s);
  }

  /// The open recording's frames' gravity where the recording holds one per frame, read from
  /// its capture at the commit (the measuring has read and kept it by then).
  void WriteFramesGravity() {
    Stmt up;
    Prepare("UPDATE frames SET gravity_x = ?, gravity_y = ?, gravity_z = ? WHERE rowid = ?",
            &up,
            "writing the frames' gravity");
    for (size_t i = 0; i < open_frame_ids.size(); ++i) {
      GravitySource origin = GravitySource::kNone;
      const auto g = open_capture->Gravity(i, &origin);
      if (!g || origin != GravitySource::kFrame) continue;
      for (int k = 0; k < 3; ++k) sqlite3_bind_double(up.s, 1 + k, (*g)[k]);
      sqlite3_bind_int64(up.s, 4, open_frame_ids[i]);
      Step(up, "writing the frames' gravity");
    }
  }

  /// The table's column names; with `types`, their declared types too.
  std::vector<std::string> TableColumns(const std::string& schema,
                                        const std::string& table,
                                        std::vector<std::string>* types = nullptr) const {
    Stmt st;
    Prepare("PRAGMA " + schema + ".table_info(" + Quoted(table) + ")", &st, "reading a table");
    std::vector<std::string> cols;
    EachRow(st, "reading a table", [&] {
      cols.push_back(Text(st, 1));
      if (types) types->push_back(Text(st, 2));
    });
    return cols;
  }

  /// Refuses a shard (attached as `other`) that is damaged or whose tables are views: a view
  /// can scan without end, and the merge copies from what it names as tables.
  void CheckShard(const std::string& shard_path) const {
    {
      Stmt st;
      Prepare("PRAGMA other.quick_check(1)", &st, "checking the shard");
      std::string verdict;
      EachRow(st, "checking the shard", [&] { verdict = Text(st, 0); });
      if (verdict != "ok") throw DbError(shard_path + ": a damaged database (" + verdict + ")");
    }
    Stmt st;
    Prepare(
        "SELECT name FROM other.sqlite_master WHERE type = 'view' AND name IN "
        "('recordings', 'frames', 'measurements', 'trees', 'profiles', 'logs', 'survey')",
        &st,
        "checking the shard");
    std::string view;
    EachRow(st, "checking the shard", [&] { view = Text(st, 0); });
    if (!view.empty())
      throw DbError(shard_path + ": its " + view +
                    " is a view, not a table (not a forsense3d results database)");
  }

  void CreateSchema() {
    Exec("PRAGMA foreign_keys = ON", "setting up");
    Exec("BEGIN IMMEDIATE", "creating the tables");
    Exec("CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT)", "creating meta");
    Exec(
        "CREATE TABLE IF NOT EXISTS recordings(id INTEGER PRIMARY KEY, path TEXT UNIQUE NOT NULL, "
        "format TEXT, num_frames INTEGER, measured_at TEXT, software_version TEXT, parameters "
        "TEXT, num_measurements INTEGER, num_trees INTEGER, num_profiles INTEGER, num_logs "
        "INTEGER)",
        "creating recordings");
    // What a recording says of its device (informative; a database written by an older
    // version gains the columns).
    {
      const std::vector<std::string> have = TableColumns("main", "recordings");
      for (const char* c : kDeviceColumns)
        if (std::find(have.begin(), have.end(), c) == have.end())
          Exec(std::string("ALTER TABLE recordings ADD COLUMN ") + c + " TEXT", "adding a column");
    }
    Exec(
        "CREATE TABLE IF NOT EXISTS frames(recording_id INTEGER NOT NULL REFERENCES "
        "recordings(id), frame TEXT NOT NULL, timestamp_s REAL, gravity_x REAL, gravity_y REAL, "
        "gravity_z REAL, world_from_camera_tx REAL, world_from_camera_ty REAL, "
        "world_from_camera_tz REAL, world_from_camera_qw REAL, world_from_camera_qx REAL, "
        "world_from_camera_qy REAL, world_from_camera_qz REAL)",
        "creating frames");
    Exec("CREATE INDEX IF NOT EXISTS frames_recording ON frames(recording_id)",
         "creating an index");
    Exec(
        "CREATE TABLE IF NOT EXISTS units(table_name TEXT, column_name TEXT, unit TEXT, "
        "PRIMARY KEY(table_name, column_name))",
        "creating units");
    for (const RowTable& t : kRowTables) {
      const detail::CellTable table = t.columns();
      const std::vector<std::string>& cols = table.names;
      std::string sql = "CREATE TABLE IF NOT EXISTS " + Quoted(t.name) +
                        "(recording_id INTEGER NOT NULL REFERENCES recordings(id)";
      for (size_t i = 0; i < cols.size(); ++i)
        sql += ", " + Quoted(cols[i]) + " " + detail::SqlTypeName(table.types[i]);
      Exec(sql + ")", "creating a measurement table");
      // A database written by an older version gains the columns this one writes.
      AddMissingColumns(t.name, table);
      Exec("CREATE INDEX IF NOT EXISTS " + std::string(t.name) + "_recording ON " + Quoted(t.name) +
               "(recording_id)",
           "creating an index");
      Stmt u;
      Prepare("INSERT OR REPLACE INTO units VALUES(?, ?, ?)", &u, "writing units");
      for (const std::string& c : cols) {
        const std::string unit = UnitOf(c);
        if (unit.empty()) continue;
        sqlite3_bind_text(u.s, 1, t.name, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(u.s, 2, c.c_str(), -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(u.s, 3, unit.c_str(), -1, SQLITE_TRANSIENT);
        Step(u, "writing units");
      }
    }
    Exec("INSERT OR IGNORE INTO meta VALUES('schema_version', '" + std::to_string(kSchemaVersion) +
             "')",
         "writing meta");
    Exec("INSERT OR REPLACE INTO meta VALUES('software_version', '" + VersionLine() + "')",
         "writing meta");
    Exec("COMMIT", "creating the tables");
  }

  /// Deletes the recording stored under `schema_path` and its rows; whether there was one.
  bool DeleteRecording(const std::string& schema_path) {
    Stmt find;
    Prepare("SELECT id FROM recordings WHERE path = ?", &find, "finding the recording");
    sqlite3_bind_text(find.s, 1, schema_path.c_str(), -1, SQLITE_TRANSIENT);
    std::vector<sqlite3_int64> ids;
    EachRow(find, "finding the recording", [&] { ids.push_back(sqlite3_column_int64(find.s, 0)); });
    for (sqlite3_int64 id : ids) {
      for (const char* t : {"frames", "measurements", "trees", "profiles", "logs", "survey"})
        Exec("DELETE FROM " + Quoted(t) + " WHERE recording_id = " + std::to_string(id),
             "removing the recording's earlier rows");
      Exec("DELETE FROM recordings WHERE id = " + std::to_string(id),
           "removing the recording's earlier rows");
    }
    return !ids.empty();
  }

  /// The columns of `cells` that `table` lacks (a protocol's heights, --heights; a database
  /// written by an older version) join it, with their types.
  void AddMissingColumns(const std::string& table, const detail::CellTable& cells) {
    const std::vector<std::string> have = TableColumns("main", table);
    const std::set<std::string> present(have.begin(), have.end());
    for (size_t i = 0; i < cells.names.size(); ++i)
      if (!present.count(cells.names[i]))
        Exec("ALTER TABLE " + Quoted(table) + " ADD COLUMN " + Quoted(cells.names[i]) + " " +
                 detail::SqlTypeName(cells.types[i]),
             "adding a column");
  }

  /// The rows of `cells` into `table` for recording `id`, each value bound as its column's
  /// type says: text as text, numbers as REAL or INTEGER, an empty or NaN cell as NULL.
  int InsertCells(const std::string& table, sqlite3_int64 id, const detail::CellTable& cells) {
    if (cells.rows.empty()) return 0;
    AddMissingColumns(table, cells);
    std::string sql = "INSERT INTO " + Quoted(table) + "(recording_id";
    for (const std::string& c : cells.names) sql += ", " + Quoted(c);
    sql += ") VALUES(?";
    for (size_t i = 0; i < cells.names.size(); ++i) sql += ", ?";
    Stmt st;
    Prepare(sql + ")", &st, "writing measurements");
    for (const std::vector<detail::Cell>& row : cells.rows) {
      sqlite3_bind_int64(st.s, 1, id);
      for (size_t c = 0; c < row.size(); ++c) {
        const int k = static_cast<int>(c) + 2;
        const detail::Cell& cell = row[c];
        if (cell.kind == detail::Cell::kNull)
          sqlite3_bind_null(st.s, k);
        else if (cell.kind == detail::Cell::kText)
          sqlite3_bind_text(st.s, k, cell.text.c_str(), -1, SQLITE_TRANSIENT);
        else if (cells.types[c] == detail::SqlType::kInteger)
          sqlite3_bind_int64(st.s, k, static_cast<sqlite3_int64>(cell.number));
        else
          sqlite3_bind_double(st.s, k, cell.number);
      }
      Step(st, "writing measurements");
    }
    return static_cast<int>(cells.rows.size());
  }
};

ResultsDb::ResultsDb(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ResultsDb::ResultsDb(ResultsDb&&) noexcept = default;
ResultsDb& ResultsDb::operator=(ResultsDb&&) noexcept = default;
ResultsDb::~ResultsDb() = default;

ResultsDb ResultsDb::Open(const std::string& path, const ResultsDbParams& params) {
  params.Check();
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  const int rc =
      sqlite3_open_v2(path.c_str(), &impl->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) impl->Fail("cannot be opened", rc);
  sqlite3_busy_timeout(impl->db, params.busy_timeout_ms);
  // Shards merged in (Merge) are files from elsewhere: SQLite's defensive mode, and no function
  // run from a schema's views or triggers.
  sqlite3_db_config(impl->db, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
  sqlite3_db_config(impl->db, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, nullptr);
  // The write-ahead log keeps readers going while a recording is written; a killed writer's
  // transaction is rolled back when the database is next opened.
  impl->Exec("PRAGMA journal_mode = WAL", "setting up");
  impl->Exec("PRAGMA synchronous = NORMAL", "setting up");
  impl->CreateSchema();
  return ResultsDb(std::move(impl));
}

const std::string& ResultsDb::path() const { return impl_->path; }

void ResultsDb::WriteRecording(const std::string& recording_path,
                               const Capture& capture,
                               const CaptureMeasurement& m,
                               const std::string& parameters_json) {
  BeginRecording(recording_path, capture, parameters_json);
  CommitRecording(m);
}

void ResultsDb::BeginRecording(const std::string& recording_path,
                               const Capture& capture,
                               const std::string& parameters_json) {
  Impl& d = *impl_;
  if (d.open_recording != 0) throw DbError(d.path + ": a recording is being written already");
  std::error_code ec;
  const std::string key = std::filesystem::absolute(recording_path, ec).lexically_normal().string();
  d.Exec("BEGIN IMMEDIATE", "starting the recording's transaction");
  d.open_frame_ids.clear();
  try {
    d.DeleteRecording(key);
    Impl::Stmt rec;
    d.Prepare(
        "INSERT INTO recordings(path, format, num_frames, measured_at, software_version, "
        "parameters, num_measurements, num_trees, num_profiles, num_logs, sensor, device_name, "
        "device_serial_number, device_firmware_version) "
        "VALUES(?, ?, ?, ?, ?, ?, 0, 0, 0, 0, ?, ?, ?, ?)",
        &rec,
        "writing the recording");
    sqlite3_bind_text(rec.s, 1, key.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(rec.s, 2, FormatDescription(capture).c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int(rec.s, 3, static_cast<int>(capture.frames.size()));
    sqlite3_bind_text(rec.s, 4, NowUtc().c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(rec.s, 5, VersionLine().c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(rec.s, 6, parameters_json.c_str(), -1, SQLITE_TRANSIENT);
    const DeviceInfo& device = capture.info.device;
    int at = 7;
    for (const std::string* v :
         {&capture.info.sensor, &device.name, &device.serial_number, &device.firmware_version}) {
      if (!v->empty()) sqlite3_bind_text(rec.s, at, v->c_str(), -1, SQLITE_TRANSIENT);
      ++at;
    }
    d.Step(rec, "writing the recording");
    const sqlite3_int64 id = sqlite3_last_insert_rowid(d.db);
    Impl::Stmt fr;
    d.Prepare("INSERT INTO frames VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
              &fr,
              "writing the frames");
    for (size_t i = 0; i < capture.frames.size(); ++i) {
      const FrameInfo& f = capture.frames[i];
      sqlite3_bind_int64(fr.s, 1, id);
      sqlite3_bind_text(fr.s, 2, f.name.c_str(), -1, SQLITE_TRANSIENT);
      if (f.timestamp_s) sqlite3_bind_double(fr.s, 3, *f.timestamp_s);
      // The gravity columns are written at the commit (WriteFramesGravity): a recording's
      // gravity is read with its frames' data (a bag's accelerometer samples lie in the depth
      // frames' chunks), which the measuring reads then anyway.
      if (f.world_from_camera) {
        const Eigen::Quaterniond q(f.world_from_camera->rotation);
        for (int k = 0; k < 3; ++k)
          sqlite3_bind_double(fr.s, 7 + k, f.world_from_camera->position_m[k]);
        sqlite3_bind_double(fr.s, 10, q.w());
        sqlite3_bind_double(fr.s, 11, q.x());
        sqlite3_bind_double(fr.s, 12, q.y());
        sqlite3_bind_double(fr.s, 13, q.z());
      }
      d.Step(fr, "writing the frames");
      d.open_frame_ids.push_back(sqlite3_last_insert_rowid(d.db));
    }
    d.open_recording = id;
    d.open_capture = &capture;
    d.counts = {0, 0, 0, 0};
  } catch (...) {
    sqlite3_exec(d.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void ResultsDb::AddRows(const CaptureMeasurement& part) {
  Impl& d = *impl_;
  if (d.open_recording == 0) throw DbError(d.path + ": AddRows without BeginRecording");
  try {
    if (!part.frames.empty())
      d.InsertCells("measurements", d.open_recording, detail::FramesCells(part.frames));
    if (!part.profiles.empty())
      d.InsertCells("profiles", d.open_recording, detail::ProfilesCells(part.profiles));
    if (!part.logs.empty()) d.InsertCells("logs", d.open_recording, detail::LogsCells(part.logs));
    d.counts[0] += static_cast<int64_t>(part.frames.size());
    d.counts[2] += static_cast<int64_t>(part.profiles.size());
    d.counts[3] += static_cast<int64_t>(part.logs.size());
  } catch (...) {
    AbortRecording();
    throw;
  }
}

void ResultsDb::CommitRecording(const CaptureMeasurement& rest) {
  Impl& d = *impl_;
  AddRows(rest);
  try {
    if (!rest.trees.empty())
      d.InsertCells("trees", d.open_recording, detail::TreesCells(rest.trees));
    if (rest.survey) d.InsertCells("survey", d.open_recording, detail::SurveyCells(*rest.survey));
    d.counts[1] += static_cast<int64_t>(rest.trees.size());
    d.WriteFramesGravity();
    Impl::Stmt up;
    d.Prepare(
        "UPDATE recordings SET num_measurements = ?, num_trees = ?, num_profiles = ?, "
        "num_logs = ? WHERE id = ?",
        &up,
        "counting the recording's rows");
    for (int k = 0; k < 4; ++k) sqlite3_bind_int64(up.s, k + 1, d.counts[static_cast<size_t>(k)]);
    sqlite3_bind_int64(up.s, 5, d.open_recording);
    d.Step(up, "counting the recording's rows");
    d.Exec("COMMIT", "committing the recording");
    d.open_recording = 0;
    d.open_capture = nullptr;
  } catch (...) {
    AbortRecording();
    throw;
  }
}

void ResultsDb::AbortRecording() {
  Impl& d = *impl_;
  if (d.open_recording == 0) return;
  sqlite3_exec(d.db, "ROLLBACK", nullptr, nullptr, nullptr);
  d.open_recording = 0;
  d.open_capture = nullptr;
}

void ResultsDb::Merge(const std::string& other_path) {
  Impl& d = *impl_;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(other_path, ec))
    throw DbError(other_path + ": no such database");
  {
    Impl::Stmt at;
    d.Prepare("ATTACH DATABASE ? AS other", &at, "attaching the shard");
    sqlite3_bind_text(at.s, 1, other_path.c_str(), -1, SQLITE_TRANSIENT);
    d.Step(at, "attaching the shard");
  }
  try {
    if (d.TableColumns("other", "recordings").empty())
      throw DbError(other_path + ": not a forsense3d results database (no recordings table)");
    d.CheckShard(other_path);
    d.Exec("BEGIN IMMEDIATE", "starting the merge");
    try {
      std::vector<std::pair<sqlite3_int64, std::string>> theirs;
      {
        Impl::Stmt st;
        d.Prepare("SELECT id, path FROM other.recordings ORDER BY id", &st, "reading the shard");
        d.EachRow(st, "reading the shard", [&] {
          if (sqlite3_column_type(st.s, 1) == SQLITE_NULL)
            throw DbError(other_path + ": a recording without a path (a damaged shard)");
          theirs.emplace_back(sqlite3_column_int64(st.s, 0), Impl::Text(st, 1));
        });
      }
      for (const auto& [their_id, path] : theirs) {
        d.DeleteRecording(path);
        // The device's columns where the shard has them (one of an older version may not).
        std::string rec_cols =
            "path, format, num_frames, measured_at, software_version, parameters, "
            "num_measurements, num_trees, num_profiles, num_logs";
        const std::vector<std::string> shard_cols = d.TableColumns("other", "recordings");
        for (const char* c : kDeviceColumns)
          if (std::find(shard_cols.begin(), shard_cols.end(), c) != shard_cols.end())
            rec_cols += std::string(", ") + c;
        d.Exec("INSERT INTO recordings(" + rec_cols + ") SELECT " + rec_cols +
                   " FROM other.recordings WHERE id = " + std::to_string(their_id),
               "copying a recording");
        const sqlite3_int64 id = sqlite3_last_insert_rowid(d.db);
        for (const char* t : {"frames", "measurements", "trees", "profiles", "logs", "survey"}) {
          // The columns both have (a shard of another version may have fewer or more).
          std::vector<std::string> mine = d.TableColumns("main", t);
          std::vector<std::string> other_types;
          const std::vector<std::string> other = d.TableColumns("other", t, &other_types);
          if (other.empty()) continue;  // a shard written before the table was
          // A protocol's heights (--heights: d_<H>m_...) join the merged table, typed as in
          // the shard.
          const std::set<std::string> in_main(mine.begin(), mine.end());
          for (size_t i = 0; i < other.size(); ++i) {
            const std::string& c = other[i];
            if (!in_main.count(c) && c.rfind("d_", 0) == 0 && c.find("m_") != std::string::npos) {
              const std::string& type = other_types[i];
              const bool known = type == "TEXT" || type == "REAL" || type == "INTEGER";
              d.Exec("ALTER TABLE main." + Quoted(t) + " ADD COLUMN " + Quoted(c) +
                         (known ? " " + type : std::string()),
                     "adding a column");
              mine.push_back(c);
            }
          }
          const std::set<std::string> have(other.begin(), other.end());
          std::string cols;
          for (const std::string& c : mine)
            if (c != "recording_id" && have.count(c)) cols += ", " + Quoted(c);
          d.Exec("INSERT INTO main." + Quoted(t) + "(recording_id" + cols + ") SELECT " +
                     std::to_string(id) + cols + " FROM other." + Quoted(t) +
                     " WHERE recording_id = " + std::to_string(their_id),
                 "copying a recording's rows");
        }
      }
      d.Exec("COMMIT", "committing the merge");
    } catch (...) {
      sqlite3_exec(d.db, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  } catch (...) {
    sqlite3_exec(d.db, "DETACH DATABASE other", nullptr, nullptr, nullptr);
    throw;
  }
  d.Exec("DETACH DATABASE other", "detaching the shard");
}

bool ResultsDb::RemoveRecording(const std::string& path) {
  Impl& d = *impl_;
  if (d.open_recording != 0) throw DbError(d.path + ": a recording is being written");
  d.Exec("BEGIN IMMEDIATE", "starting the removal");
  try {
    const bool removed = d.DeleteRecording(path);
    d.Exec("COMMIT", "committing the removal");
    return removed;
  } catch (...) {
    sqlite3_exec(d.db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<DbRecording> ResultsDb::Recordings() const {
  Impl::Stmt st;
  impl_->Prepare(
      "SELECT path, format, num_frames, num_measurements, num_trees, num_profiles, "
      "num_logs FROM recordings ORDER BY path",
      &st,
      "reading the recordings");
  std::vector<DbRecording> out;
  impl_->EachRow(st, "reading the recordings", [&] {
    DbRecording r;
    r.path = Impl::Text(st, 0);
    r.format = Impl::Text(st, 1);
    r.num_frames = sqlite3_column_int(st.s, 2);
    r.num_measurements = sqlite3_column_int(st.s, 3);
    r.num_trees = sqlite3_column_int(st.s, 4);
    r.num_profiles = sqlite3_column_int(st.s, 5);
    r.num_logs = sqlite3_column_int(st.s, 6);
    out.push_back(r);
  });
  return out;
}

std::string ResultsDb::TableCsv(const std::string& table, const std::string& recording_path) const {
  static const char* const kTables[] = {
      "measurements", "trees", "profiles", "logs", "survey", "frames"};
  if (std::find(std::begin(kTables), std::end(kTables), table) == std::end(kTables))
    throw DbError(impl_->path + ": no table \"" + table + "\" of rows");
  bool found = false;
  for (const DbRecording& r : Recordings()) found = found || r.path == recording_path;
  if (!found) throw DbError(impl_->path + ": no recording " + recording_path);
  std::vector<std::string> cols = impl_->TableColumns("main", table);
  cols.erase(std::remove(cols.begin(), cols.end(), "recording_id"), cols.end());
  std::string select;
  for (const std::string& c : cols) select += (select.empty() ? "" : ", ") + Quoted(c);
  Impl::Stmt st;
  impl_->Prepare("SELECT " + select + " FROM " + Quoted(table) +
                     " WHERE recording_id = (SELECT id FROM recordings WHERE path = ?)"
                     " ORDER BY rowid",
                 &st,
                 "reading a table");
  sqlite3_bind_text(st.s, 1, recording_path.c_str(), -1, SQLITE_TRANSIENT);
  std::string csv;
  for (size_t i = 0; i < cols.size(); ++i) csv += (i ? "," : "") + CsvField(cols[i]);
  csv += '\n';
  impl_->EachRow(st, "reading a table", [&] {
    for (size_t i = 0; i < cols.size(); ++i) {
      const int type = sqlite3_column_type(st.s, static_cast<int>(i));
      std::string cell;
      if (type == SQLITE_FLOAT) {
        char buf[40];
        std::snprintf(buf, sizeof(buf), "%.17g", sqlite3_column_double(st.s, static_cast<int>(i)));
        cell = buf;
      } else {
        cell = Impl::Text(st, static_cast<int>(i));
      }
      csv += (i ? "," : "") + CsvField(cell);
    }
    csv += '\n';
  });
  return csv;
}

bool ResultsDb::Consistent(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  {
    Impl::Stmt st;
    impl_->Prepare("PRAGMA integrity_check", &st, "checking the database");
    if (sqlite3_step(st.s) != SQLITE_ROW) return fail("integrity check did not run");
    const std::string ok = Impl::Text(st, 0);
    if (ok != "ok") return fail("integrity check: " + ok);
  }
  Impl::Stmt st;
  impl_->Prepare(
      "SELECT r.path, r.num_frames, (SELECT count(*) FROM frames WHERE recording_id = r.id), "
      "r.num_measurements, (SELECT count(*) FROM measurements WHERE recording_id = r.id), "
      "r.num_trees, (SELECT count(*) FROM trees WHERE recording_id = r.id), r.num_profiles, "
      "(SELECT count(*) FROM profiles WHERE recording_id = r.id), r.num_logs, (SELECT count(*) "
      "FROM logs WHERE recording_id = r.id) FROM recordings r",
      &st,
      "checking the database");
  std::string mismatch;
  impl_->EachRow(st, "checking the database", [&] {
    for (int k = 1; k < 11 && mismatch.empty(); k += 2)
      if (sqlite3_column_int(st.s, k) != sqlite3_column_int(st.s, k + 1))
        mismatch = Impl::Text(st, 0) + ": " + std::to_string(sqlite3_column_int(st.s, k + 1)) +
                   " rows where " + std::to_string(sqlite3_column_int(st.s, k)) + " were written";
  });
  if (!mismatch.empty()) return fail(mismatch);
  // Rows whose recording is gone.
  for (const char* t : {"frames", "measurements", "trees", "profiles", "logs", "survey"}) {
    Impl::Stmt o;
    impl_->Prepare("SELECT count(*) FROM " + Quoted(t) +
                       " WHERE recording_id NOT IN (SELECT id FROM recordings)",
                   &o,
                   "checking the database");
    if (sqlite3_step(o.s) == SQLITE_ROW && sqlite3_column_int(o.s, 0) > 0)
      return fail(std::string(t) + ": rows of no recording");
  }
  return true;
}

}  // namespace forsense3d
