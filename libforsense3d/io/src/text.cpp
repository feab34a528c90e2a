#include "forsense3d/io/text.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "forsense3d/io/capture.hpp"

namespace forsense3d {
namespace {

constexpr const char* kBlanks = " \t\r\n";

std::string ReadOpened(std::ifstream& in, const std::string& path, uint64_t max_bytes) {
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    throw CaptureError(path,
                       "is " + std::to_string(size) + " bytes, more than the " +
                           std::to_string(max_bytes) + " this reader takes");
  std::string bytes;
  if (!ec) bytes.reserve(static_cast<size_t>(size));
  // Read in blocks up to the bound: the file may grow, or not be a regular file at all.
  char block[65536];
  while (in) {
    in.read(block, sizeof(block));
    const std::streamsize got = in.gcount();
    if (got <= 0) break;
    if (bytes.size() + static_cast<uint64_t>(got) > max_bytes)
      throw CaptureError(
          path, "holds more than the " + std::to_string(max_bytes) + " bytes this reader takes");
    bytes.append(block, static_cast<size_t>(got));
  }
  if (in.bad()) throw CaptureError(path, "could not be read to its end (read error)");
  return bytes;
}

}  // namespace

std::string ReadFileWhole(const std::string& path, uint64_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaptureError(path, "cannot be read");
  return ReadOpened(in, path, max_bytes);
}

std::optional<std::string> ReadFileIfPresent(const std::string& path, uint64_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return ReadOpened(in, path, max_bytes);
}

std::string Trim(const std::string& s) { return TrimChars(s, kBlanks); }

std::string TrimChars(const std::string& s, const char* chars) {
  const size_t a = s.find_first_not_of(chars);
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(chars);
  return s.substr(a, b - a + 1);
}

std::optional<double> ParseNumber(const std::string& text) {
  const std::string t = Trim(text);
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || errno == ERANGE) return std::nullopt;
  return v;
}

std::vector<std::vector<std::string>> ParseCsv(const std::string& text,
                                               std::vector<int>* first_lines) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, any = false;
  int line = 1, record_line = 1;
  auto end_record = [&] {
    record.push_back(field);
    records.push_back(record);
    if (first_lines) first_lines->push_back(record_line);
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = any = true;
    } else if (c == ',') {
      record.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r') {  // CR LF, or CR alone, ends the line (LF was counted above)
        ++line;
        if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
      }
      if (any || !field.empty()) end_record();
      record.clear();
      field.clear();
      any = false;
      record_line = line;
    } else {
      field += c;
      any = true;
    }
  }
  if (any || !field.empty()) end_record();
  return records;
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string CsvNumber(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

}  // namespace forsense3d
