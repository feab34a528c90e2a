#include "forsense3d/results/results_db.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "../test_util.hpp"
#include "forsense3d/io/text.hpp"
#include "forsense3d/results/results_io.hpp"
#include "forsense3d/walkby/measure_capture.hpp"

namespace forsense3d {
namespace {

/// A recording's capture and measurement with `frames` frames and `sections` profile rows per
/// frame (values made up but typed as the pipeline writes them).
struct Fake {
  Capture capture;
  CaptureMeasurement m;
};
Fake MakeFake(int frames, int sections, double dbh_cm) {
  Fake f;
  f.capture.format = RecordingFormat::kCapture;
  for (int i = 0; i < frames; ++i) {
    FrameInfo fi;
    fi.name = std::to_string(100000 + i).substr(1);
    fi.timestamp_s = i / 30.0;
    fi.gravity_in_camera = Eigen::Vector3d(0, 1, 0);
    f.capture.frames.push_back(fi);
    FrameRow r;
    r.frame = fi.name;
    r.status = MeasureStatus::kOk;
    r.diameter_cm = {dbh_cm + 2.0, dbh_cm, dbh_cm - 1.5};
    r.detail = "a \"quoted\", detail";
    f.m.frames.push_back(r);
    for (int s = 0; s < sections; ++s) {
      ProfileRow p;
      p.frame = fi.name;
      p.height_m = 0.3 + 0.05 * s;
      p.status = MeasureStatus::kOk;
      p.diameter_cm = dbh_cm + 0.01 * s;
      f.m.profiles.push_back(p);
    }
  }
  TreeRow t;
  t.n_frames = frames;
  t.n_frames_ok = frames;
  f.m.trees.push_back(t);
  LogRow l;
  l.product = "sawlog";
  f.m.logs.push_back(l);
  return f;
}

int Count(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  int n = -1;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW)
    n = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  sqlite3_close(db);
  return n;
}

/// The text of a query's first cell, and its SQLite type.
std::pair<std::string, std::string> TextAndType(const std::string& db_path,
                                                const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* st = nullptr;
  std::pair<std::string, std::string> out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(st, 0);
    out.first = t ? reinterpret_cast<const char*>(t) : "(null)";
    static const char* const kTypes[] = {"?", "integer", "real", "text", "blob", "null"};
    out.second = kTypes[sqlite3_column_type(st, 0)];
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(ResultsDb, NamesIdsAndTagsComeBackAsWritten) {
  // Frame names, tree ids and tags that read as numbers stay text; the measurements join
  // the frames on every row.
  testing::TempDir tmp;
  const std::string path = tmp / "r.db";
  ResultsDb db = ResultsDb::Open(path);
  Fake f = MakeFake(13, 2, 30.0);
  for (size_t i = 0; i < f.capture.frames.size(); ++i) {  // 000000 ... 000012
    const std::string name = std::to_string(1000000 + i).substr(1);
    f.capture.frames[i].name = name;
    f.m.frames[i].frame = name;
    f.m.profiles[2 * i].frame = name;
    f.m.profiles[2 * i + 1].frame = name;
  }
  for (FrameRow& r : f.m.frames) r.tree_id = "01";
  f.m.trees.front().tree_id = "01";
  f.m.trees.front().tag = "007";
  TreeRow t2 = f.m.trees.front();
  t2.tree_id = "1e3";
  t2.tag = "1e3";
  t2.planted_row = 0;  // not given: NULL
  t2.n_frames = 12;
  f.m.trees.front().planted_row = 4;
  f.m.trees.push_back(t2);
  db.WriteRecording(tmp / "rec", f.capture, f.m, OptionsToJson(MeasureOptions()));
  EXPECT_EQ(TextAndType(path, "SELECT frame FROM measurements WHERE frame = '000012'"),
            std::make_pair(std::string("000012"), std::string("text")));
  EXPECT_EQ(TextAndType(path, "SELECT frame FROM measurements ORDER BY rowid LIMIT 1"),
            std::make_pair(std::string("000000"), std::string("text")));
  EXPECT_EQ(TextAndType(path, "SELECT tree_id FROM measurements LIMIT 1"),
            std::make_pair(std::string("01"), std::string("text")));
  EXPECT_EQ(TextAndType(path, "SELECT tag FROM trees WHERE tree_id = '01'"),
            std::make_pair(std::string("007"), std::string("text")));
  EXPECT_EQ(TextAndType(path, "SELECT tag FROM trees WHERE tree_id = '1e3'"),
            std::make_pair(std::string("1e3"), std::string("text")));
  EXPECT_EQ(TextAndType(path, "SELECT n_frames FROM trees WHERE tree_id = '1e3'"),
            std::make_pair(std::string("12"), std::string("integer")));
  EXPECT_EQ(TextAndType(path, "SELECT row FROM trees WHERE tree_id = '01'"),
            std::make_pair(std::string("4"), std::string("integer")));
  EXPECT_EQ(TextAndType(path, "SELECT row FROM trees WHERE tree_id = '1e3'").second, "null");
  EXPECT_EQ(TextAndType(path, "SELECT dbh_cm FROM measurements LIMIT 1").second, "real");
  EXPECT_EQ(TextAndType(path, "SELECT frame FROM profiles LIMIT 1").second, "text");
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements"), 13);
  EXPECT_EQ(
      Count(path, "SELECT count(*) FROM measurements m JOIN frames f USING (recording_id, frame)"),
      13);
  EXPECT_EQ(
      Count(path, "SELECT count(*) FROM profiles p JOIN frames f USING (recording_id, frame)"), 26);
  // The declared types.
  EXPECT_EQ(Count(path,
                  "SELECT count(*) FROM pragma_table_info('measurements') WHERE "
                  "(name = 'frame' AND type = 'TEXT') OR (name = 'dbh_cm' AND type = 'REAL')"),
            2);
  EXPECT_EQ(Count(path,
                  "SELECT count(*) FROM pragma_table_info('trees') WHERE "
                  "(name = 'tag' AND type = 'TEXT') OR (name = 'n_frames' AND type = 'INTEGER')"),
            2);
}

TEST(ResultsDb, ARecordingsTablesComeBackAsTheirCsv) {
  testing::TempDir tmp;
  ResultsDb db = ResultsDb::Open(tmp / "r.db");
  Fake f = MakeFake(4, 2, 30.0);
  f.m.trees.front().tag = "A, 7";  // quoted in the CSV
  f.m.trees.front().diameter_cm[1].value = 31.25;
  db.WriteRecording(tmp / "rec", f.capture, f.m, OptionsToJson(MeasureOptions()));
  const std::vector<TreeRow> trees = ParseTreesCsv(db.TableCsv("trees", tmp / "rec"), "db");
  ASSERT_EQ(trees.size(), f.m.trees.size());
  EXPECT_EQ(trees[0].tree_id, f.m.trees[0].tree_id);
  EXPECT_EQ(trees[0].tag, "A, 7");
  EXPECT_EQ(trees[0].n_frames, f.m.trees[0].n_frames);
  EXPECT_NEAR(trees[0].Get(Quantity::kDbh).value, f.m.trees[0].Get(Quantity::kDbh).value, 1e-9);
  EXPECT_EQ(ParseCsv(db.TableCsv("measurements", tmp / "rec")).size(), f.m.frames.size() + 1);
  EXPECT_THROW(db.TableCsv("trees", tmp / "other"), DbError);
  EXPECT_THROW(db.TableCsv("recordings; DROP TABLE trees", tmp / "rec"), DbError);
}

TEST(ResultsDb, SchemaHoldsEveryTableWithUnits) {
  testing::TempDir tmp;
  const std::string path = tmp / "r.db";
  ResultsDb db = ResultsDb::Open(path);
  const Fake f = MakeFake(3, 4, 30.0);
  db.WriteRecording(tmp / "rec-a", f.capture, f.m, OptionsToJson(MeasureOptions()));
  EXPECT_EQ(Count(path, "SELECT count(*) FROM recordings"), 1);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM frames"), 3);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements"), 3);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM profiles"), 12);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM trees"), 1);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM logs"), 1);
  // Numbers are numbers, not text; empty cells are NULL; text survives its CSV quoting.
  EXPECT_EQ(Count(path,
                  "SELECT count(*) FROM measurements WHERE typeof(dbh_cm) = 'real' AND "
                  "dbh_cm = 30.0"),
            3);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements WHERE straightness IS NULL"), 3);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements WHERE detail = 'a \"quoted\", detail'"),
            3);
  EXPECT_EQ(Count(path,
                  "SELECT count(*) FROM units WHERE table_name = 'measurements' AND "
                  "column_name = 'dbh_cm' AND unit = 'cm'"),
            1);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM meta WHERE key = 'schema_version'"), 1);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM survey"), 0);  // not a survey

  // A walk-by's survey: the plot's line and one per planted row.
  Fake walk = MakeFake(2, 1, 25.0);
  SurveyStats& s = walk.m.survey.emplace();
  s.stems = 5;
  s.stems_with_dbh = 4;
  s.area_ha = 0.02;
  s.stems_per_ha = 250.0;
  s.basal_area_m2 = 0.2;
  s.basal_area_m2_per_ha = 10.0;
  s.qmd_cm = 25.2;
  s.position_frame = PositionFrame::kWorld;
  PlantedRow row;
  row.number = 1;
  row.stems = 5;
  row.stems_with_dbh = 4;
  row.basal_area_m2 = 0.2;
  row.qmd_cm = 25.2;
  row.spacing_m = 3.0;
  row.gaps_m = {{6.0, 0.0, 1.4}, {9.0, 0.1, 1.4}};
  s.planted_rows.push_back(row);
  db.WriteRecording(tmp / "walk", walk.capture, walk.m, OptionsToJson(MeasureOptions()));
  EXPECT_EQ(Count(path, "SELECT count(*) FROM survey"), 2);
  EXPECT_EQ(Count(path,
                  "SELECT count(*) FROM survey WHERE row = 'all' AND stems = 5 AND "
                  "basal_area_m2_per_ha = 10.0 AND num_gaps = 2"),
            1);
  EXPECT_EQ(Count(path,
                  "SELECT count(*) FROM survey WHERE row = 1 AND spacing_m = 3.0 AND gaps_m = "
                  "'6.000 0.000 1.400;9.000 0.100 1.400' AND stems_per_ha IS NULL"),
            1);
  EXPECT_EQ(Count(path,
                  "SELECT count(*) FROM units WHERE table_name = 'survey' AND column_name = "
                  "'basal_area_m2_per_ha' AND unit = 'm2/ha'"),
            1);
  db.WriteRecording(
      tmp / "walk", walk.capture, walk.m, OptionsToJson(MeasureOptions()));  // replaced
  EXPECT_EQ(Count(path, "SELECT count(*) FROM survey"), 2);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM recordings WHERE parameters LIKE '{%'"), 2);
  std::string why;
  EXPECT_TRUE(db.Consistent(&why)) << why;
}

TEST(ResultsDb, ReRunningARecordingReplacesItsRows) {
  testing::TempDir tmp;
  const std::string path = tmp / "r.db";
  ResultsDb db = ResultsDb::Open(path);
  const Fake a = MakeFake(5, 3, 30.0), b = MakeFake(2, 3, 40.0);
  db.WriteRecording(tmp / "rec-a", a.capture, a.m, OptionsToJson(MeasureOptions()));
  db.WriteRecording(tmp / "rec-b", b.capture, b.m, OptionsToJson(MeasureOptions()));
  db.WriteRecording(tmp / "rec-a", b.capture, b.m, OptionsToJson(MeasureOptions()));  // rec-a again
  // The same recording by another spelling of its path.
  db.WriteRecording(tmp / "x/../rec-b", b.capture, b.m, OptionsToJson(MeasureOptions()));
  const std::vector<DbRecording> r = db.Recordings();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].num_frames, 2);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements"), 4);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements WHERE dbh_cm = 30.0"), 0);
  EXPECT_TRUE(db.Consistent());
  // Reopening keeps everything.
  EXPECT_EQ(ResultsDb::Open(path).Recordings().size(), 2u);
}

TEST(ResultsDb, ARecordingWrittenInPartsIsOneTransaction) {
  testing::TempDir tmp;
  const std::string path = tmp / "s.db";
  ResultsDb db = ResultsDb::Open(path);
  const Fake a = MakeFake(6, 4, 30.0);
  db.WriteRecording(tmp / "rec", a.capture, a.m, OptionsToJson(MeasureOptions()));
  // Streamed again, in three parts: frames 0-1, 2-3, then the rest with the trees.
  Fake b = MakeFake(6, 4, 33.0);
  b.capture.frames[3].gravity_in_camera.reset();  // a frame without gravity
  db.BeginRecording(tmp / "rec", b.capture, OptionsToJson(MeasureOptions()));
  EXPECT_THROW(db.BeginRecording(tmp / "other", b.capture, OptionsToJson(MeasureOptions())),
               DbError);
  for (int part = 0; part < 2; ++part) {
    CaptureMeasurement rows;
    rows.frames.assign(b.m.frames.begin() + 2 * part, b.m.frames.begin() + 2 * part + 2);
    rows.profiles.assign(b.m.profiles.begin() + 8 * part, b.m.profiles.begin() + 8 * part + 8);
    db.AddRows(rows);
  }
  // A reader sees the earlier rows until the commit.
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements WHERE dbh_cm = 30.0"), 6);
  CaptureMeasurement rest;
  rest.frames.assign(b.m.frames.begin() + 4, b.m.frames.end());
  rest.profiles.assign(b.m.profiles.begin() + 16, b.m.profiles.end());
  rest.trees = b.m.trees;
  rest.logs = b.m.logs;
  db.CommitRecording(rest);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements WHERE dbh_cm = 33.0"), 6);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements"), 6);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM profiles"), 24);
  // The frames' gravity, written at the commit, where a frame has one.
  EXPECT_EQ(Count(path, "SELECT count(*) FROM frames WHERE gravity_y = 1.0 AND gravity_x = 0.0"),
            5);
  EXPECT_EQ(Count(path, "SELECT count(*) FROM frames WHERE gravity_y IS NULL AND frame = '00003'"),
            1);
  std::string why;
  EXPECT_TRUE(db.Consistent(&why)) << why;
  ASSERT_EQ(db.Recordings().size(), 1u);
  EXPECT_EQ(db.Recordings()[0].num_profiles, 24);
  // Aborted half-way: the recording keeps its committed rows.
  db.BeginRecording(tmp / "rec", a.capture, OptionsToJson(MeasureOptions()));
  CaptureMeasurement some;
  some.frames = a.m.frames;
  db.AddRows(some);
  db.AbortRecording();
  EXPECT_EQ(Count(path, "SELECT count(*) FROM measurements WHERE dbh_cm = 33.0"), 6);
  EXPECT_TRUE(db.Consistent(&why)) << why;
  EXPECT_THROW(db.AddRows(some), DbError);  // no recording open
}

TEST(ResultsDb, AWriterKilledMidRecordingLeavesTheDatabaseConsistent) {
  testing::TempDir tmp;
  const std::string path = tmp / "kill.db";
  { ResultsDb::Open(path); }
  std::mt19937 rng(2027);
  int killed_mid_write = 0;
  for (int round = 0; round < 4; ++round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // Writes two big recordings over and over until killed.
      try {
        ResultsDb db = ResultsDb::Open(path);
        const Fake big = MakeFake(200, 60, 30.0), small = MakeFake(50, 60, 35.0);
        for (int k = 0;; ++k)
          db.WriteRecording(k % 2 ? "/rec/one" : "/rec/two",
                            k % 4 < 2 ? big.capture : small.capture,
                            k % 4 < 2 ? big.m : small.m,
                            OptionsToJson(MeasureOptions()));
      } catch (...) {
      }
      _exit(1);
    }
    usleep(static_cast<useconds_t>(std::uniform_int_distribution<int>(150000, 600000)(rng)));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    waitpid(child, &status, 0);
    killed_mid_write += WIFSIGNALED(status);
    ResultsDb db = ResultsDb::Open(path);
    std::string why;
    EXPECT_TRUE(db.Consistent(&why)) << "round " << round << ": " << why;
    for (const DbRecording& r : db.Recordings())
      EXPECT_TRUE(r.num_frames == 200 || r.num_frames == 50) << r.path;
  }
  EXPECT_EQ(killed_mid_write, 4);
}

TEST(ResultsDb, ADiskThatFillsMidRecordingIsSaidAndLosesNothing) {
  // A child process whose files may not grow past 256 KiB (RLIMIT_FSIZE: writes beyond it fail
  // as on a full disk) writes a large recording into a database holding a smaller one.
  testing::TempDir tmp;
  const std::string path = tmp / "full.db";
  const Fake small = MakeFake(3, 2, 25.0);
  ResultsDb::Open(path).WriteRecording(
      tmp / "small", small.capture, small.m, OptionsToJson(MeasureOptions()));
  const pid_t pid = fork();
  if (pid == 0) {
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim = {256 * 1024, 256 * 1024};
    setrlimit(RLIMIT_FSIZE, &lim);
    const Fake big = MakeFake(400, 60, 31.0);
    try {
      ResultsDb db = ResultsDb::Open(path);
      db.WriteRecording(tmp / "big", big.capture, big.m, OptionsToJson(MeasureOptions()));
    } catch (const DbError& e) {
      const std::string what = e.what();
      _exit(what.find(path) != std::string::npos ? 3 : 4);
    }
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3) << "the writer must fail with a DbError naming the file";
  ResultsDb db = ResultsDb::Open(path);
  std::string why;
  EXPECT_TRUE(db.Consistent(&why)) << why;
  ASSERT_EQ(db.Recordings().size(), 1u);  // the earlier recording, whole
  EXPECT_EQ(db.Recordings()[0].num_frames, 3);
}

TEST(ResultsDb, ShardsMergeIntoOneDatabase) {
  testing::TempDir tmp;
  const Fake a = MakeFake(3, 2, 30.0), b = MakeFake(4, 2, 31.0), c = MakeFake(2, 2, 32.0);
  {
    ResultsDb s1 = ResultsDb::Open(tmp / "s1.db");
    s1.WriteRecording("/survey/r1", a.capture, a.m, OptionsToJson(MeasureOptions()));
    s1.WriteRecording("/survey/r2", b.capture, b.m, OptionsToJson(MeasureOptions()));
    ResultsDb s2 = ResultsDb::Open(tmp / "s2.db");
    s2.WriteRecording("/survey/r3", c.capture, c.m, OptionsToJson(MeasureOptions()));
    s2.WriteRecording(
        "/survey/r2", c.capture, c.m, OptionsToJson(MeasureOptions()));  // r2 measured again
  }
  ResultsDb all = ResultsDb::Open(tmp / "all.db");
  all.Merge(tmp / "s1.db");
  all.Merge(tmp / "s2.db");
  all.Merge(tmp / "s2.db");  // merging twice changes nothing
  const std::vector<DbRecording> r = all.Recordings();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].path, "/survey/r1");
  EXPECT_EQ(r[0].num_frames, 3);
  EXPECT_EQ(r[1].num_frames, 2);  // the later shard's r2
  EXPECT_EQ(Count(tmp / "all.db", "SELECT count(*) FROM measurements"), 3 + 2 + 2);
  EXPECT_TRUE(all.Consistent());
  std::ofstream(tmp / "junk.db") << "not a database at all, just some text that is long enough";
  EXPECT_THROW(all.Merge(tmp / "junk.db"), DbError);
  EXPECT_THROW(all.Merge(tmp / "missing.db"), DbError);
  EXPECT_TRUE(all.Consistent());
}

TEST(ResultsDb, TheDeviceARecordingNamesIsKeptAndMergedAndOldDatabasesGainItsColumns) {
  testing::TempDir tmp;
  Fake a = MakeFake(2, 1, 30.0);
  a.capture.info.sensor = "Intel RealSense D435";
  a.capture.info.device.name = "Intel RealSense D435";
  a.capture.info.device.serial_number = "728612070259";
  a.capture.info.device.firmware_version = "05.09.14.00";
  a.capture.info.device.records = {{"Name", "Intel RealSense D435"}};
  const Fake b = MakeFake(2, 1, 31.0);  // says nothing of its device
  {
    ResultsDb s = ResultsDb::Open(tmp / "s.db");
    s.WriteRecording("/survey/sdk.bag", a.capture, a.m, OptionsToJson(MeasureOptions()));
    s.WriteRecording("/survey/plain", b.capture, b.m, OptionsToJson(MeasureOptions()));
  }
  auto cell = [&](const std::string& db, const char* col, const char* path) {
    return TextAndType(
        db, std::string("SELECT ") + col + " FROM recordings WHERE path = '" + path + "'");
  };
  EXPECT_EQ(cell(tmp / "s.db", "device_serial_number", "/survey/sdk.bag").first, "728612070259");
  EXPECT_EQ(cell(tmp / "s.db", "device_firmware_version", "/survey/sdk.bag").first, "05.09.14.00");
  EXPECT_EQ(cell(tmp / "s.db", "sensor", "/survey/sdk.bag").first, "Intel RealSense D435");
  EXPECT_EQ(cell(tmp / "s.db", "device_name", "/survey/plain").second, "null");
  // Merged into another database, the columns come along.
  {
    ResultsDb all = ResultsDb::Open(tmp / "all.db");
    all.Merge(tmp / "s.db");
  }
  EXPECT_EQ(cell(tmp / "all.db", "device_name", "/survey/sdk.bag").first, "Intel RealSense D435");
  // A database of an older version, without the columns, gains them when opened; its shards
  // merge into a new database with NULL there.
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((tmp / "s.db").c_str(), &db), SQLITE_OK);
    for (const char* c :
         {"sensor", "device_name", "device_serial_number", "device_firmware_version"})
      ASSERT_EQ(sqlite3_exec(db,
                             (std::string("ALTER TABLE recordings DROP COLUMN ") + c).c_str(),
                             nullptr,
                             nullptr,
                             nullptr),
                SQLITE_OK)
          << sqlite3_errmsg(db);
    sqlite3_close(db);
  }
  {
    ResultsDb fresh = ResultsDb::Open(tmp / "fresh.db");
    fresh.Merge(tmp / "s.db");  // the old shard, without the device's columns
    EXPECT_TRUE(fresh.Consistent());
  }
  EXPECT_EQ(cell(tmp / "fresh.db", "device_name", "/survey/sdk.bag").second, "null");
  {
    ResultsDb old = ResultsDb::Open(tmp / "s.db");  // gains the columns
    old.WriteRecording("/survey/sdk.bag", a.capture, a.m, OptionsToJson(MeasureOptions()));
  }
  EXPECT_EQ(cell(tmp / "s.db", "device_serial_number", "/survey/sdk.bag").first, "728612070259");
}

TEST(ResultsDb, ARemovedRecordingTakesAllItsRowsAndLeavesTheOthers) {
  testing::TempDir tmp;
  const Fake a = MakeFake(3, 2, 30.0), b = MakeFake(4, 2, 31.0);
  ResultsDb db = ResultsDb::Open(tmp / "r.db");
  db.WriteRecording("/survey/r1", a.capture, a.m, OptionsToJson(MeasureOptions()));
  db.WriteRecording("/survey/r2", b.capture, b.m, OptionsToJson(MeasureOptions()));
  EXPECT_FALSE(db.RemoveRecording("/survey/none"));
  EXPECT_TRUE(db.RemoveRecording("/survey/r1"));
  EXPECT_FALSE(db.RemoveRecording("/survey/r1"));
  const std::vector<DbRecording> r = db.Recordings();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].path, "/survey/r2");
  for (const char* t : {"frames", "measurements", "trees", "profiles", "logs"})
    EXPECT_EQ(Count(tmp / "r.db",
                    std::string("SELECT count(*) FROM ") + t +
                        " WHERE recording_id NOT IN (SELECT id FROM recordings)"),
              0)
        << t;
  EXPECT_EQ(Count(tmp / "r.db", "SELECT count(*) FROM measurements"),
            static_cast<int>(b.m.frames.size()));
  EXPECT_TRUE(db.Consistent());
  EXPECT_TRUE(db.RemoveRecording("/survey/r2"));
  EXPECT_TRUE(db.Recordings().empty());
  EXPECT_EQ(Count(tmp / "r.db", "SELECT count(*) FROM frames"), 0);
}

/// Runs `sql` on the SQLite file at `path` (the test's own changes to a shard).
void ExecOn(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  EXPECT_EQ(rc, SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(db);
}

TEST(ResultsDb, AShardThatIsDamagedOrHoldsViewsIsRefusedAndChangesNothing) {
  testing::TempDir tmp;
  const Fake a = MakeFake(3, 2, 30.0);
  ResultsDb all = ResultsDb::Open(tmp / "all.db");
  {
    ResultsDb good = ResultsDb::Open(tmp / "good.db");
    good.WriteRecording("/survey/r1", a.capture, a.m, OptionsToJson(MeasureOptions()));
  }
  all.Merge(tmp / "good.db");
  auto shard = [&](const std::string& name) {
    {
      ResultsDb s = ResultsDb::Open(tmp / name);
      s.WriteRecording("/survey/" + name, a.capture, a.m, OptionsToJson(MeasureOptions()));
    }
    ExecOn(tmp / name, "PRAGMA journal_mode = DELETE");
    return std::string(tmp / name);
  };
  // A table replaced by a view that counts without end.
  const std::string view = shard("view.db");
  ExecOn(view,
         "DROP TABLE profiles; CREATE VIEW profiles AS WITH RECURSIVE n(x) AS (SELECT 1 UNION ALL "
         "SELECT x + 1 FROM n) SELECT x AS recording_id FROM n");
  try {
    all.Merge(view);
    ADD_FAILURE() << "a shard whose profiles is a view was merged";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("profiles is a view"), std::string::npos) << e.what();
  }
  // A recording without its path.
  const std::string null_path = shard("null-path.db");
  ExecOn(null_path,
         "PRAGMA writable_schema = ON; UPDATE sqlite_master SET sql = replace(sql, 'path TEXT "
         "UNIQUE NOT NULL', 'path TEXT UNIQUE') WHERE name = 'recordings'; PRAGMA writable_schema "
         "= OFF;");
  ExecOn(null_path, "UPDATE recordings SET path = NULL");
  EXPECT_THROW(all.Merge(null_path), DbError);
  // Pages overwritten past the header: the file still opens, its b-trees do not.
  const std::string damaged = shard("damaged.db");
  const auto bytes = std::filesystem::file_size(damaged);
  ASSERT_GT(bytes, 8192u);
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096 + 100);
    const std::string junk(static_cast<size_t>(bytes) - 4096 - 200, '\x5a');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  EXPECT_THROW(all.Merge(damaged), DbError);
  // None of it entered.
  ASSERT_EQ(all.Recordings().size(), 1u);
  EXPECT_EQ(all.Recordings()[0].path, "/survey/r1");
  std::string why;
  EXPECT_TRUE(all.Consistent(&why)) << why;
}

TEST(ResultsDb, AProtocolsHeightsJoinTheTablesAndSurviveAMerge) {
  testing::TempDir tmp;
  Fake a = MakeFake(2, 1, 30.0);
  for (FrameRow& r : a.m.frames) {
    r.protocol_heights_m = {1.3};
    r.protocol_diameter_cm = {30.4};
    r.protocol_status = {MeasureStatus::kOk};
  }
  {
    ResultsDb shard = ResultsDb::Open(tmp / "shard.db");
    shard.WriteRecording("/survey/r1", a.capture, a.m, OptionsToJson(MeasureOptions()));
  }
  EXPECT_EQ(
      Count(tmp / "shard.db", "SELECT count(*) FROM measurements WHERE \"d_1.30m_cm\" = 30.4"), 2);
  ResultsDb all = ResultsDb::Open(tmp / "all.db");
  all.Merge(tmp / "shard.db");
  EXPECT_EQ(Count(tmp / "all.db", "SELECT count(*) FROM measurements WHERE \"d_1.30m_cm\" = 30.4"),
            2);
  EXPECT_TRUE(all.Consistent());
}

TEST(ResultsDb, LockedReadOnlyAndForeignFilesAreClearErrors) {
  testing::TempDir tmp;
  const Fake a = MakeFake(2, 1, 30.0);
  const std::string path = tmp / "r.db";
  ResultsDb db = ResultsDb::Open(path);
  // Another process holds the write lock: an error saying so, after the busy timeout.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);
  ResultsDbParams quick;
  quick.busy_timeout_ms = 50;
  ResultsDb second = ResultsDb::Open(tmp / "other.db", quick);
  (void)second;
  try {
    ResultsDb locked = ResultsDb::Open(path, quick);
    locked.WriteRecording("/r", a.capture, a.m, OptionsToJson(MeasureOptions()));
    ADD_FAILURE() << "no error";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("another process holds the database"), std::string::npos)
        << e.what();
  }
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  db.WriteRecording("/r", a.capture, a.m, OptionsToJson(MeasureOptions()));
  // A read-only folder: the database cannot be created there.
  if (geteuid() != 0) {  // root writes anywhere
    std::filesystem::create_directories(tmp / "ro");
    chmod((tmp / "ro").c_str(), 0555);
    EXPECT_THROW(ResultsDb::Open(tmp / "ro/r.db"), DbError);
    chmod((tmp / "ro").c_str(), 0755);
  }
  std::ofstream(tmp / "text.db") << "this is a text file and not an SQLite database, clearly so";
  try {
    ResultsDb::Open(tmp / "text.db");
    ADD_FAILURE() << "no error";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("not a readable SQLite database"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace forsense3d
