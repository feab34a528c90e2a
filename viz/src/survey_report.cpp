#include "forsense3d/viz/survey_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "forsense3d/core/version.hpp"

namespace forsense3d::viz {

namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A number with `digits` decimals; "" when it is not finite.
std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

/// The stand's figures over the point-cloud method's trees.
struct StandFigures {
  int trees = 0, with_dbh = 0, forked = 0, positioned = 0, geo = 0;
  double mean_dbh_cm = NAN, qmd_cm = NAN, basal_area_m2 = 0.0, harvestable_m3 = 0.0;
};

StandFigures Figures(const std::vector<const TreeRow*>& trees) {
  StandFigures f;
  double sum = 0.0, sum_sq = 0.0;
  for (const TreeRow* t : trees) {
    ++f.trees;
    const double d = t->Get(Quantity::kDbh).value;
    if (std::isfinite(d)) {
      ++f.with_dbh;
      sum += d;
      sum_sq += d * d;
      f.basal_area_m2 += M_PI / 4.0 * (0.01 * d) * (0.01 * d);
    }
    if (std::isfinite(t->harvestable_m3.value)) f.harvestable_m3 += t->harvestable_m3.value;
    f.forked += t->forked;
    f.positioned += t->HasPosition();
    f.geo += std::isfinite(t->latitude_deg) && std::isfinite(t->longitude_deg);
  }
  if (f.with_dbh > 0) {
    f.mean_dbh_cm = sum / f.with_dbh;
    f.qmd_cm = std::sqrt(sum_sq / f.with_dbh);
  }
  return f;
}

void WriteHead(std::ostringstream& h, const std::string& title) {
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
    << Escape(title) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:2em;color:#222}"
       "table{border-collapse:collapse;margin:1em 0}"
       "th,td{border:1px solid #bbb;padding:2px 6px;text-align:right}"
       "th{background:#e8efe4;cursor:pointer}td.t{text-align:left}"
       ".figures td:first-child{text-align:left}"
       "figure{display:inline-block;margin:0 1em 1em 0}figure img{max-width:420px}"
       "svg{background:#fafaf7;border:1px solid #ccc}\n"
    << "</style>\n</head>\n<body>\n<h1>" << Escape(title) << "</h1>\n";
}

void WriteFigures(std::ostringstream& h, const SurveyReportInput& in, const StandFigures& f) {
  h << "<p>" << Escape(in.source) << "</p>\n<h2>The stand</h2>\n<table class=\"figures\">\n";
  auto row = [&](const std::string& what, const std::string& value) {
    h << "<tr><td>" << what << "</td><td>" << value << "</td></tr>\n";
  };
  row("trees", std::to_string(f.trees));
  row("trees with a DBH", std::to_string(f.with_dbh));
  row("mean DBH (cm)", Num(f.mean_dbh_cm, 1));
  row("quadratic mean DBH (cm)", Num(f.qmd_cm, 1));
  row("basal area (m&sup2;)", Num(f.basal_area_m2, 3));
  row("harvestable volume, 0.3-2.7 m (m&sup3;)", Num(f.harvestable_m3, 3));
  row("forked stems", std::to_string(f.forked));
  row("trees with a position", std::to_string(f.positioned));
  row("trees with latitude and longitude", std::to_string(f.geo));
  h << "</table>\n";
  if (in.survey_table.size() < 2) return;
  h << "<h2>Planted rows</h2>\n<table id=\"survey\">\n<tr>";
  for (const std::string& c : in.survey_table[0]) h << "<th>" << Escape(c) << "</th>";
  h << "</tr>\n";
  for (size_t r = 1; r < in.survey_table.size(); ++r) {
    h << "<tr>";
    for (const std::string& c : in.survey_table[r]) h << "<td>" << Escape(c) << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n";
}

void WriteTreeTable(std::ostringstream& h, const std::vector<const TreeRow*>& trees) {
  static const char* const kHeads[] = {"tree",
                                       "DBH (cm)",
                                       "D0.3 (cm)",
                                       "D2.7 (cm)",
                                       "outline DBH (cm)",
                                       "straightness",
                                       "lean (deg)",
                                       "harvestable (m&sup3;)",
                                       "quality",
                                       "fork group",
                                       "tag",
                                       "x (m)",
                                       "y (m)",
                                       "latitude",
                                       "longitude"};
  h << "<h2>The trees</h2>\n<p>A click on a column's head sorts by it.</p>\n"
    << "<table id=\"trees\">\n<thead><tr>";
  for (const char* c : kHeads) h << "<th>" << c << "</th>";
  h << "</tr></thead>\n<tbody>\n";
  for (const TreeRow* t : trees) {
    auto td = [&](const std::string& v) { h << "<td>" << v << "</td>"; };
    h << "<tr><td class=\"t\">" << Escape(t->tree_id) << "</td>";
    td(Num(t->Get(Quantity::kDbh).value, 2));
    td(Num(t->Get(Quantity::kD030).value, 2));
    td(Num(t->Get(Quantity::kD270).value, 2));
    td(Num(t->outline_cm[1], 2));
    td(Num(t->straightness.value, 4));
    td(Num(t->lean_deg.value, 1));
    td(Num(t->harvestable_m3.value, 4));
    h << "<td class=\"t\">" << ToString(t->quality) << "</td>";
    td(t->fork_group != 0 ? std::to_string(t->fork_group) : "");
    h << "<td class=\"t\">" << Escape(t->tag) << "</td>";
    td(Num(t->position_m[0], 2));
    td(Num(t->position_m[1], 2));
    td(Num(t->latitude_deg, 7));
    td(Num(t->longitude_deg, 7));
    h << "</tr>\n";
  }
  h << "</tbody>\n</table>\n";
}

/// The gaps of survey.csv's gaps_m cells ("x y z;x y z"), as (x, y).
std::vector<std::pair<double, double>> Gaps(const std::vector<std::vector<std::string>>& table) {
  std::vector<std::pair<double, double>> gaps;
  if (table.empty()) return gaps;
  const auto col = std::find(table[0].begin(), table[0].end(), "gaps_m") - table[0].begin();
  for (size_t r = 1; r < table.size(); ++r) {
    if (static_cast<size_t>(col) >= table[r].size()) continue;
    std::string cell = table[r][static_cast<size_t>(col)];
    std::replace(cell.begin(), cell.end(), ';', '\n');
    std::istringstream lines(cell);
    for (std::string line; std::getline(lines, line);) {
      std::istringstream xyz(line);
      double x = NAN, y = NAN;
      if (xyz >> x >> y) gaps.emplace_back(x, y);
    }
  }
  return gaps;
}

void WriteMap(std::ostringstream& h,
              const std::vector<const TreeRow*>& trees,
              const std::vector<std::pair<double, double>>& gaps) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const TreeRow* t : trees)
    if (t->HasPosition()) {
      x0 = std::min(x0, t->position_m[0]), x1 = std::max(x1, t->position_m[0]);
      y0 = std::min(y0, t->position_m[1]), y1 = std::max(y1, t->position_m[1]);
    }
  if (!(x1 >= x0)) return;
  const double w = 900.0, margin = 40.0;  // room for the largest circle at the edges
  const double span = std::max({x1 - x0, y1 - y0, 1.0});
  const double s = (w - 2 * margin) / span;
  const double height = (y1 - y0) * s + 2 * margin;
  auto px = [&](double x) { return Num(margin + (x - x0) * s, 1); };
  auto py = [&](double y) { return Num(height - margin - (y - y0) * s, 1); };
  h << "<h2>Map</h2>\n<p>Each tree at its position (metres), its circle's size its DBH; crosses "
       "mark the gaps in the rows.</p>\n<svg id=\"map\" xmlns=\"http://www.w3.org/2000/svg\" "
       "width=\""
    << w << "\" height=\"" << Num(height, 0) << "\">\n";
  for (const TreeRow* t : trees) {
    if (!t->HasPosition()) continue;
    const double d = t->Get(Quantity::kDbh).value;
    // Twice the stem's true radius on the map's scale, within 3 to 24 pixels.
    const double r = std::isfinite(d) ? std::clamp(0.01 * d * s, 3.0, 24.0) : 3.0;
    h << "<circle cx=\"" << px(t->position_m[0]) << "\" cy=\"" << py(t->position_m[1]) << "\" r=\""
      << Num(r, 1) << "\" fill=\"" << (std::isfinite(d) ? "#5a8f3c" : "#bbb")
      << "\" fill-opacity=\"0.7\"><title>tree " << Escape(t->tree_id) << ": DBH "
      << (std::isfinite(d) ? Num(d, 1) + " cm" : std::string("not measured"));
    if (std::isfinite(t->latitude_deg))
      h << ", " << Num(t->latitude_deg, 7) << ", " << Num(t->longitude_deg, 7);
    h << "</title></circle>\n<text x=\"" << px(t->position_m[0]) << "\" y=\""
      << py(t->position_m[1]) << "\" font-size=\"9\" dy=\"-6\">" << Escape(t->tree_id)
      << "</text>\n";
  }
  for (const auto& [x, y] : gaps)
    h << "<text class=\"gap\" x=\"" << px(x) << "\" y=\"" << py(y)
      << "\" font-size=\"14\" fill=\"#c0392b\" text-anchor=\"middle\">&#215;</text>\n";
  h << "</svg>\n";
}

void WriteHistogram(std::ostringstream& h,
                    const std::string& id,
                    const std::string& title,
                    const std::vector<double>& values,
                    double bin,
                    int digits) {
  if (values.empty()) return;
  const double lo = std::floor(*std::min_element(values.begin(), values.end()) / bin) * bin;
  const double hi = *std::max_element(values.begin(), values.end());
  const int n = std::max(1, static_cast<int>(std::floor((hi - lo) / bin)) + 1);
  std::vector<int> counts(static_cast<size_t>(n), 0);
  for (double v : values)
    ++counts[static_cast<size_t>(std::min(n - 1, static_cast<int>((v - lo) / bin)))];
  const int top = *std::max_element(counts.begin(), counts.end());
  const double w = 600.0, ht = 200.0, bw = (w - 40.0) / n;
  h << "<h2>" << title << "</h2>\n<svg id=\"" << id
    << "\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << ht + 30
    << "\">\n";
  for (int k = 0; k < n; ++k) {
    const double bh = (ht - 20.0) * counts[static_cast<size_t>(k)] / top;
    h << "<rect x=\"" << Num(20.0 + k * bw, 1) << "\" y=\"" << Num(ht - bh, 1) << "\" width=\""
      << Num(std::max(1.0, bw - 2.0), 1) << "\" height=\"" << Num(bh, 1)
      << "\" fill=\"#5a8f3c\"><title>" << Num(lo + k * bin, digits) << " to "
      << Num(lo + (k + 1) * bin, digits) << ": " << counts[static_cast<size_t>(k)]
      << "</title></rect>\n";
  }
  h << "<text x=\"20\" y=\"" << ht + 20 << "\" font-size=\"11\">" << Num(lo, digits)
    << "</text><text x=\"" << w - 20 << "\" y=\"" << ht + 20
    << "\" font-size=\"11\" text-anchor=\"end\">" << Num(lo + n * bin, digits) << "</text>\n"
    << "</svg>\n";
}

void WritePictures(std::ostringstream& h, const SurveyReportInput& in) {
  if (in.pictures.empty()) return;
  h << "<h2>Pictures</h2>\n";
  for (const auto& [id, files] : in.pictures) {
    h << "<h3>Tree " << Escape(id) << "</h3>\n";
    for (const auto& [name, png] : files)
      h << "<figure><img alt=\"" << Escape(name) << " of tree " << Escape(id)
        << "\" src=\"data:image/png;base64," << Base64(png) << "\"><figcaption>" << Escape(name)
        << "</figcaption></figure>\n";
  }
}

/// Sorting the trees' table by a click on a column's head: numbers as numbers, empty cells
/// last; a second click reverses.
void WriteScript(std::ostringstream& h) {
  h << "<script>\n"
       "document.querySelectorAll('#trees th').forEach(function (th, col) {\n"
       "  th.addEventListener('click', function () {\n"
       "    var body = document.querySelector('#trees tbody');\n"
       "    var rows = Array.prototype.slice.call(body.rows);\n"
       "    var up = th.getAttribute('data-up') !== '1';\n"
       "    th.setAttribute('data-up', up ? '1' : '0');\n"
       "    rows.sort(function (a, b) {\n"
       "      var x = a.cells[col].textContent, y = b.cells[col].textContent;\n"
       "      if (x === '' || y === '') return (x === '') - (y === '');\n"
       "      var p = parseFloat(x), q = parseFloat(y);\n"
       "      var c = isNaN(p) || isNaN(q) ? x.localeCompare(y) : p - q;\n"
       "      return up ? c : -c;\n"
       "    });\n"
       "    rows.forEach(function (r) { body.appendChild(r); });\n"
       "  });\n"
       "});\n"
       "</script>\n";
}

}  // namespace

std::string Base64(const std::string& bytes) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t v = 0;
    for (size_t k = 0; k < 3; ++k)
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? kAlphabet[(v >> (18 - 6 * k)) & 63u] : '=';
  }
  return out;
}

std::string SurveyReportHtml(const SurveyReportInput& in) {
  std::vector<const TreeRow*> trees;
  for (const TreeRow& t : in.trees)
    if (t.method == Method::k3d) trees.push_back(&t);
  std::vector<double> dbh, straightness;
  for (const TreeRow* t : trees) {
    if (std::isfinite(t->Get(Quantity::kDbh).value)) dbh.push_back(t->Get(Quantity::kDbh).value);
    if (std::isfinite(t->straightness.value)) straightness.push_back(t->straightness.value);
  }
  std::ostringstream h;
  WriteHead(h, in.title);
  WriteFigures(h, in, Figures(trees));
  WriteTreeTable(h, trees);
  WriteMap(h, trees, Gaps(in.survey_table));
  WriteHistogram(h, "dbh", "DBH (cm)", dbh, 2.0, 0);
  WriteHistogram(h, "straightness", "Straightness", straightness, 0.01, 2);
  WritePictures(h, in);
  h << "<p>Made by " << Escape(VersionLine()) << ".</p>\n";
  WriteScript(h);
  h << "</body>\n</html>\n";
  return h.str();
}

}  // namespace forsense3d::viz
