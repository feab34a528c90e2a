// The cells and column tables of the result CSVs (private to the library): one table per
// file serves both writing and reading, so the two cannot drift apart.
#pragma once

#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/io/text.hpp"
#include "forsense3d/measure/status.hpp"
#include "forsense3d/results/results.hpp"

namespace forsense3d::detail {

// ---- cells -------------------------------------------------------------------------------

inline std::string Num(double v, int digits) { return CsvNumber(v, digits); }

inline std::string StatusText(const std::optional<MeasureStatus>& s) {
  return s ? ToString(*s) : "";
}
inline std::optional<MeasureStatus> ParseOptionalStatus(const std::string& t) {
  if (t.empty()) return std::nullopt;
  return ParseMeasureStatus(t);
}
inline std::string GravityText(const std::optional<GravityOrigin>& g) {
  return g ? ToString(*g) : "";
}
inline std::optional<GravityOrigin> ParseOptionalGravity(const std::string& t) {
  if (t.empty()) return std::nullopt;
  return ParseGravityOrigin(t);
}

inline double ParseNum(const std::string& cell) {
  if (cell.empty()) return kNotMeasured;
  const std::optional<double> v = ParseNumber(cell);
  if (!v) throw std::invalid_argument("\"" + cell + "\" is not a number");
  return *v;
}
inline int ParseInt(const std::string& cell) {
  size_t used = 0;
  const int v = std::stoi(cell, &used);
  if (used != cell.size()) throw std::invalid_argument("\"" + cell + "\" is not an integer");
  return v;
}

// ---- a column table: its name, type, and how a row writes and reads the cell -------------

/// A column's SQL type in the results database (ResultsDb): frame names, tree ids, tags and
/// enum names TEXT, measured numbers REAL, counts INTEGER.
enum class SqlType { kText, kReal, kInteger };
inline const char* SqlTypeName(SqlType t) {
  return t == SqlType::kReal ? "REAL" : t == SqlType::kInteger ? "INTEGER" : "TEXT";
}

/// `write` gives the cell's text: for a text column the value itself (WriteCsv quotes it
/// where it must), for a number its CSV digits. A number column also gives `number`, the value
/// itself, which the database binds (NaN: not measured, NULL).
template <typename Row>
struct Column {
  std::string name;
  std::function<std::string(const Row&)> write;
  std::function<void(Row&, const std::string&)> read;
  SqlType type = SqlType::kText;
  std::function<double(const Row&)> number;
};

/// A number column: `get` the value, written with `digits` significant digits; `set` takes
/// the parsed cell (NaN when empty).
template <typename Row>
Column<Row> RealColumn(std::string name,
                       std::function<double(const Row&)> get,
                       int digits,
                       std::function<void(Row&, double)> set) {
  return Column<Row>{std::move(name),
                     [get, digits](const Row& r) { return Num(get(r), digits); },
                     [set](Row& r, const std::string& c) { set(r, ParseNum(c)); },
                     SqlType::kReal,
                     get};
}

/// A count column: `get` the value; with `zero_empty`, 0 is written (and read) as an empty
/// cell (not given), NULL in the database.
template <typename Row>
Column<Row> CountColumn(std::string name,
                        std::function<int(const Row&)> get,
                        std::function<void(Row&, int)> set,
                        bool zero_empty = false) {
  return Column<Row>{std::move(name),
                     [get, zero_empty](const Row& r) {
                       const int v = get(r);
                       return zero_empty && v == 0 ? std::string() : std::to_string(v);
                     },
                     [set](Row& r, const std::string& c) {
                       const int v = c.empty() ? 0 : ParseInt(c);
                       // A count is 0 .. 1e9, so that two of them add up inside an int.
                       if (v < 0 || v > 1000000000)
                         throw std::invalid_argument("\"" + c + "\" is not a count");
                       set(r, v);
                     },
                     SqlType::kInteger,
                     [get, zero_empty](const Row& r) {
                       const int v = get(r);
                       return zero_empty && v == 0 ? std::numeric_limits<double>::quiet_NaN()
                                                   : static_cast<double>(v);
                     }};
}

/// A text column: `get` the text, `set` from the cell.
template <typename Row>
Column<Row> StringColumn(std::string name,
                         std::function<std::string(const Row&)> get,
                         std::function<void(Row&, const std::string&)> set) {
  return Column<Row>{std::move(name), std::move(get), std::move(set), SqlType::kText, nullptr};
}

/// A number column over a double field of the row, written with `digits` significant digits.
template <typename Row>
Column<Row> NumberColumn(const char* name, double Row::*field, int digits) {
  return RealColumn<Row>(
      name,
      [field](const Row& r) { return r.*field; },
      digits,
      [field](Row& r, double v) { r.*field = v; });
}

/// A whole-number column over an int field; with `zero_empty`, 0 is written (and read) as an
/// empty cell (not given).
template <typename Row>
Column<Row> IntColumn(const char* name, int Row::*field, bool zero_empty = false) {
  return CountColumn<Row>(
      name,
      [field](const Row& r) { return r.*field; },
      [field](Row& r, int v) { r.*field = v; },
      zero_empty);
}

/// A text column over a string field.
template <typename Row>
Column<Row> TextColumn(const char* name, std::string Row::*field) {
  return StringColumn<Row>(
      name,
      [field](const Row& r) { return r.*field; },
      [field](Row& r, const std::string& c) { r.*field = c; });
}

/// A column over an enum field: its ToString name; `parse` reads it.
template <typename Row, typename Enum>
Column<Row> EnumColumn(const char* name, Enum Row::*field, Enum (*parse)(const std::string&)) {
  return StringColumn<Row>(
      name,
      [field](const Row& r) { return std::string(ToString(r.*field)); },
      [field, parse](Row& r, const std::string& c) { r.*field = parse(c); });
}

/// A column over an optional enum field: its ToString name, empty when unset; `parse` reads it.
template <typename Row, typename Enum>
Column<Row> OptionalEnumColumn(const char* name,
                               std::optional<Enum> Row::*field,
                               Enum (*parse)(const std::string&)) {
  return StringColumn<Row>(
      name,
      [field](const Row& r) { return std::string((r.*field) ? ToString(*(r.*field)) : ""); },
      [field, parse](Row& r, const std::string& c) {
        if (c.empty())
          (r.*field).reset();
        else
          r.*field = parse(c);
      });
}

/// Three number columns over a 3-vector field of the row (x, y, z), `digits` decimals each.
template <typename Row>
void AddVectorColumns(std::vector<Column<Row>>& cols,
                      const char* const (&names)[3],
                      std::array<double, 3> Row::*field,
                      int digits) {
  for (size_t k = 0; k < 3; ++k)
    cols.push_back(RealColumn<Row>(
        names[k],
        [field, k](const Row& r) { return (r.*field)[k]; },
        digits,
        [field, k](Row& r, double v) { (r.*field)[k] = v; }));
}

/// A table's cells as the database takes them: each column's name and type, and per row each
/// cell's value (NULL: an empty text or count, a NaN number).
struct Cell {
  enum Kind { kNull, kNumber, kText } kind = kNull;
  double number = 0.0;
  std::string text;
};
struct CellTable {
  std::vector<std::string> names;
  std::vector<SqlType> types;
  std::vector<std::vector<Cell>> rows;
};

template <typename Row>
CellTable Cells(const std::vector<Column<Row>>& cols, const std::vector<Row>& rows) {
  CellTable t;
  for (const Column<Row>& c : cols) {
    t.names.push_back(c.name);
    t.types.push_back(c.type);
  }
  for (const Row& r : rows) {
    std::vector<Cell> cells(cols.size());
    for (size_t i = 0; i < cols.size(); ++i) {
      Cell& cell = cells[i];
      if (cols[i].number) {
        cell.number = cols[i].number(r);
        if (std::isfinite(cell.number)) cell.kind = Cell::kNumber;
      } else {
        cell.text = cols[i].write(r);
        if (!cell.text.empty()) cell.kind = Cell::kText;
      }
    }
    t.rows.push_back(std::move(cells));
  }
  return t;
}

template <typename Row>
std::string WriteCsv(const std::vector<Column<Row>>& cols, const std::vector<Row>& rows) {
  std::ostringstream s;
  for (size_t i = 0; i < cols.size(); ++i) s << (i ? "," : "") << cols[i].name;
  s << '\n';
  for (const Row& r : rows) {
    for (size_t i = 0; i < cols.size(); ++i) {
      s << (i ? "," : "");
      if (cols[i].type == SqlType::kText)
        s << CsvField(cols[i].write(r));
      else
        s << cols[i].write(r);
    }
    s << '\n';
  }
  return s.str();
}

/// The rows of CSV `text` (from `path`, which errors name).
template <typename Row>
std::vector<Row> ParseCsvRows(const std::vector<Column<Row>>& cols,
                              const std::string& text,
                              const std::string& path) {
  const std::vector<std::vector<std::string>> records = ParseCsv(text);
  if (records.empty()) throw CaptureError(path, "is empty (no header line)");
  // Columns by their header name; a column the file lacks keeps its default.
  std::vector<const Column<Row>*> by_index;
  for (const std::string& name : records[0]) {
    const Column<Row>* found = nullptr;
    for (const Column<Row>& c : cols)
      if (name == c.name) found = &c;
    by_index.push_back(found);
  }
  std::vector<Row> rows;
  for (size_t i = 1; i < records.size(); ++i) {
    if (records[i].size() != by_index.size())
      throw CaptureError(path,
                         "line " + std::to_string(i + 1) + ": " +
                             std::to_string(records[i].size()) + " fields, the header has " +
                             std::to_string(by_index.size()));
    Row r;
    for (size_t k = 0; k < by_index.size(); ++k) {
      if (!by_index[k]) continue;
      try {
        by_index[k]->read(r, records[i][k]);
      } catch (const std::exception& e) {
        throw CaptureError(
            path, "line " + std::to_string(i + 1) + ", " + by_index[k]->name + ": " + e.what());
      }
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

template <typename Row>
std::vector<Row> ReadCsv(const std::vector<Column<Row>>& cols, const std::string& path) {
  return ParseCsvRows(cols, ReadFileWhole(path), path);
}

/// The result tables' cells (results_io.cpp, stem_rows_io.cpp): the columns of the CSV each
/// writes (FramesCsv and the others), with their types, for the database.
CellTable FramesCells(const std::vector<FrameRow>& frames);
CellTable TreesCells(const std::vector<TreeRow>& trees);
CellTable ProfilesCells(const std::vector<ProfileRow>& rows);
CellTable LogsCells(const std::vector<LogRow>& rows);
CellTable SurveyCells(const SurveyStats& survey);

}  // namespace forsense3d::detail
