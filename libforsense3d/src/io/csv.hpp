// CSV fields (private to the library): RFC 4180 quoting.
#pragma once

#include <string>

namespace forsense3d::detail {

/// `s` as one CSV field: quoted, with inner quotes doubled, when it holds a comma, a quote or
/// a line break.
inline std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace forsense3d::detail
