// The cells and column tables of the result CSVs (private to the library): one table per
// file serves both writing and reading, so the two cannot drift apart.
#pragma once

#include <array>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "forsense3d/io/capture.hpp"
#include "forsense3d/measure/status.hpp"
#include "forsense3d/pipeline/results.hpp"
#include "io/csv.hpp"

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
  size_t used = 0;
  const double v = std::stod(cell, &used);
  if (used != cell.size()) throw std::invalid_argument("\"" + cell + "\" is not a number");
  return v;
}
inline int ParseInt(const std::string& cell) {
  size_t used = 0;
  const int v = std::stoi(cell, &used);
  if (used != cell.size()) throw std::invalid_argument("\"" + cell + "\" is not an integer");
  return v;
}

// ---- a column table: its name, and how a row writes and reads the cell --------------------

template <typename Row>
struct Column {
  const char* name;
  std::function<std::string(const Row&)> write;
  std::function<void(Row&, const std::string&)> read;
};

/// A number column over a double field of the row, written with `digits` significant digits.
template <typename Row>
Column<Row> NumberColumn(const char* name, double Row::*field, int digits) {
  return Column<Row>{name,
                     [field, digits](const Row& r) { return Num(r.*field, digits); },
                     [field](Row& r, const std::string& c) { r.*field = ParseNum(c); }};
}

/// A whole-number column over an int field; with `zero_empty`, 0 is written (and read) as an
/// empty cell (not given).
template <typename Row>
Column<Row> IntColumn(const char* name, int Row::*field, bool zero_empty = false) {
  return Column<Row>{
      name,
      [field, zero_empty](const Row& r) {
        return zero_empty && r.*field == 0 ? std::string() : std::to_string(r.*field);
      },
      [field](Row& r, const std::string& c) { r.*field = c.empty() ? 0 : ParseInt(c); }};
}

/// A text column over a string field (quoted when it must be).
template <typename Row>
Column<Row> TextColumn(const char* name, std::string Row::*field) {
  return Column<Row>{name,
                     [field](const Row& r) { return CsvField(r.*field); },
                     [field](Row& r, const std::string& c) { r.*field = c; }};
}

/// A column over an optional enum field: its ToString name, empty when unset; `parse` reads it.
template <typename Row, typename Enum>
Column<Row> OptionalEnumColumn(const char* name,
                               std::optional<Enum> Row::*field,
                               Enum (*parse)(const std::string&)) {
  return Column<Row>{
      name,
      [field](const Row& r) { return std::string((r.*field) ? ToString(*(r.*field)) : ""); },
      [field, parse](Row& r, const std::string& c) {
        if (c.empty())
          (r.*field).reset();
        else
          r.*field = parse(c);
      }};
}

/// Three number columns over a 3-vector field of the row (x, y, z), `digits` decimals each.
template <typename Row>
void AddVectorColumns(std::vector<Column<Row>>& cols,
                      const char* const (&names)[3],
                      std::array<double, 3> Row::*field,
                      int digits) {
  for (size_t k = 0; k < 3; ++k)
    cols.push_back({names[k],
                    [field, k, digits](const Row& r) { return Num((r.*field)[k], digits); },
                    [field, k](Row& r, const std::string& c) { (r.*field)[k] = ParseNum(c); }});
}

template <typename Row>
std::string WriteCsv(const std::vector<Column<Row>>& cols, const std::vector<Row>& rows) {
  std::ostringstream s;
  for (size_t i = 0; i < cols.size(); ++i) s << (i ? "," : "") << cols[i].name;
  s << '\n';
  for (const Row& r : rows) {
    for (size_t i = 0; i < cols.size(); ++i) s << (i ? "," : "") << cols[i].write(r);
    s << '\n';
  }
  return s.str();
}

template <typename Row>
std::vector<Row> ReadCsv(const std::vector<Column<Row>>& cols, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaptureError(path, "cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  const std::vector<std::vector<std::string>> records = ParseCsv(text.str());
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

}  // namespace forsense3d::detail
