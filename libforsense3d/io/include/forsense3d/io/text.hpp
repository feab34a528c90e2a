#pragma once
// Text files, one way each for every reader and writer: a file read whole within a bound,
// blanks trimmed, numbers read strictly, CSV records with RFC 4180 quoting, CSV fields written.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace forsense3d {

/// The largest file the readers take whole by default (JSON, CSV, a folder's lists): 1 GiB.
inline constexpr uint64_t kMaxTextFileBytes = uint64_t{1} << 30;

/// The bytes of the file at `path`. Throws CaptureError naming the file when it cannot be opened
/// or read, or when it holds more than `max_bytes` (then it is not the file its name says).
std::string ReadFileWhole(const std::string& path, uint64_t max_bytes = kMaxTextFileBytes);

/// ReadFileWhole, or std::nullopt when the file cannot be opened (a file a folder may lack). A
/// file over `max_bytes`, or one that fails part-way, still throws.
std::optional<std::string> ReadFileIfPresent(const std::string& path,
                                             uint64_t max_bytes = kMaxTextFileBytes);

/// `s` without spaces, tabs, CRs and LFs at either end.
std::string Trim(const std::string& s);

/// `s` without the characters of `chars` at either end.
std::string TrimChars(const std::string& s, const char* chars);

/// The whole of `text` (blanks at either end allowed) as a number, as strtod reads it ("nan" and
/// "inf" included); std::nullopt when it is empty, holds anything else, or is out of a double's
/// range.
std::optional<double> ParseNumber(const std::string& text);

/// The records of CSV `text` (RFC 4180: quoted fields may hold commas, doubled quotes and line
/// breaks; CR LF or LF line ends), each a list of fields, unquoted and untrimmed. A last line
/// without a line end counts; empty lines are skipped. With `first_lines`, the line (from 1)
/// each record starts on, for errors.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text,
                                               std::vector<int>* first_lines = nullptr);

/// `s` as one CSV field: quoted, with inner quotes doubled, when it holds a comma, a quote or a
/// line break.
std::string CsvField(const std::string& s);

/// `v` with `digits` decimals, or an empty field when it is not finite (not measured).
std::string CsvNumber(double v, int digits);

}  // namespace forsense3d
