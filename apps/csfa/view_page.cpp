#include "view_page.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "csfa/error.h"
#include "viewer/assets.h"

namespace csfa::cli {
namespace {

// Fixed formatting keeps the page byte-identical for identical scans.
void appendNumber(std::string& out, double v, const char* format) {
  char buffer[64];
  const int n = std::snprintf(buffer, sizeof buffer, format, std::isfinite(v) ? v : 0.0);
  out.append(buffer, static_cast<std::size_t>(n));
}

// A JSON array of numbers, formatted by `format` ("%.3f": mm to the micrometre).
template <class Range, class Get>
std::string numberArray(const Range& range, const char* format, Get get) {
  std::string out = "[";
  bool first = true;
  for (const auto& item : range)
    for (double v : get(item)) {
      if (!first) out += ',';
      first = false;
      appendNumber(out, v, format);
    }
  return out + "]";
}

std::vector<double> xyz(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
std::vector<double> scalar(double v) { return {v}; }

std::size_t strideFor(std::size_t count, std::size_t max) {
  return count <= max ? 1 : (count + max - 1) / max;
}

// Colour range: the 2nd to 98th percentile of the finite values, so that a few outliers do not wash out
// the rest, widened about its middle to at least 5 % of its magnitude so that a near-constant metric
// (raster spacing on a plate) is not stretched into colourful noise.
std::pair<double, double> valueRange(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  if (v.empty()) return {0.0, 1.0};
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
  };
  double lo = at(0.02), hi = at(0.98);
  const double minWidth = 0.05 * std::max(std::abs(lo), std::abs(hi));
  if (hi - lo < minWidth) {
    const double mid = 0.5 * (lo + hi);
    lo = mid - 0.5 * minWidth;
    hi = mid + 0.5 * minWidth;
  }
  return {lo, hi};
}

struct Decimated {
  std::vector<Eigen::Vector3d> points, normals, path, pathNormals, boundary;
  std::vector<std::vector<double>> values;  // per metric, per kept point
  std::vector<double> pointProbe, pathProbe, boundaryProbe;
  std::size_t pointStride = 1, probeStride = 1, boundaryTotal = 0;
};

// Every k-th point and every k-th probe target of the path; all boundary probes up to the same budget.
Decimated decimate(const ViewScene& s, std::size_t maxPoints) {
  Decimated d;
  d.pointStride = strideFor(s.points.size(), maxPoints);
  d.values.resize(s.metrics.size());
  for (std::size_t i = 0; i < s.points.size(); i += d.pointStride) {
    d.points.push_back(s.points[i]);
    if (!s.pointNormals.empty()) d.normals.push_back(s.pointNormals[i]);
    for (std::size_t m = 0; m < s.metrics.size(); ++m) d.values[m].push_back(s.metrics[m].values[i]);
    d.pointProbe.push_back(static_cast<double>(s.pointProbe[i]));
  }
  d.probeStride = strideFor(s.probes.size(), maxPoints);
  for (const auto& p : s.probes) d.boundaryTotal += p.boundary ? 1 : 0;
  const std::size_t boundaryStride = strideFor(d.boundaryTotal, maxPoints);
  std::size_t boundarySeen = 0;
  for (std::size_t i = 0; i < s.probes.size(); ++i) {
    const bool last = i + 1 == s.probes.size();
    if (i % d.probeStride == 0 || last) {
      d.path.push_back(s.probes[i].target);
      if (!s.probeNormals.empty()) d.pathNormals.push_back(s.probeNormals[i]);
      d.pathProbe.push_back(static_cast<double>(i));
    }
    if (s.probes[i].boundary && boundarySeen++ % boundaryStride == 0) {
      d.boundary.push_back(s.probes[i].target);
      d.boundaryProbe.push_back(static_cast<double>(i));
    }
  }
  return d;
}

std::string decimationNote(const ViewScene& s, const Decimated& d) {
  if (d.pointStride == 1 && d.probeStride == 1 && d.boundary.size() == d.boundaryTotal) return "";
  return "Decimated for a smooth browser view: showing " + std::to_string(d.points.size()) + " of " +
         std::to_string(s.points.size()) + " points (every " + std::to_string(d.pointStride) + ")," + " " +
         std::to_string(d.path.size()) + " of " + std::to_string(s.probes.size()) + " path vertices, " +
         std::to_string(d.boundary.size()) + " of " + std::to_string(d.boundaryTotal) +
         " boundary probes. Rerun csfa view with --max-points to change.";
}

std::string meshJson(const TriangleMesh& mesh) {
  std::string indices = "[";
  for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      if (f + k > 0) indices += ',';
      indices += std::to_string(mesh.faces[f][static_cast<std::size_t>(k)]);
    }
  return "{\"positions\":" + numberArray(mesh.vertices, "%.3f", xyz) + ",\"indices\":" + indices + "]}";
}

// The colour metrics as [{"key", "label", "range": [lo, hi], "values": [...]}, ...].
std::string metricsJson(const ViewScene& s, const Decimated& d) {
  std::string out = "[";
  for (std::size_t m = 0; m < s.metrics.size(); ++m) {
    const auto [lo, hi] = valueRange(d.values[m]);
    nlohmann::json head = {{"key", s.metrics[m].key}, {"label", s.metrics[m].label}};
    std::string item = head.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    item.pop_back();
    item += ",\"range\":" + numberArray(std::vector<double>{lo, hi}, "%.6g", scalar);
    item += ",\"values\":" + numberArray(d.values[m], "%.6g", scalar) + "}";
    out += (m ? "," : "") + item;
  }
  return out + "]";
}

std::string dataJson(const ViewScene& s, const Decimated& d) {
  nlohmann::json head = {{"title", s.title},
                         {"mesh_name", s.meshName},
                         {"points_total", s.points.size()},
                         {"probes_total", s.probes.size()},
                         {"boundary_total", d.boundaryTotal},
                         {"point_stride", d.pointStride},
                         {"decimation_note", decimationNote(s, d)},
                         {"step_mm", s.step ? nlohmann::json(*s.step) : nlohmann::json(nullptr)}};
  std::string out = head.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out.pop_back();  // the closing brace; the arrays follow
  out += ",\"metrics\":" + metricsJson(s, d);
  out += ",\"points\":" + numberArray(d.points, "%.3f", xyz);
  out += ",\"point_normals\":" + numberArray(d.normals, "%.3f", xyz);
  out += ",\"point_probe\":" + numberArray(d.pointProbe, "%.0f", scalar);
  out += ",\"path\":" + numberArray(d.path, "%.3f", xyz);
  out += ",\"path_normals\":" + numberArray(d.pathNormals, "%.3f", xyz);
  out += ",\"path_probe\":" + numberArray(d.pathProbe, "%.0f", scalar);
  out += ",\"boundary\":" + numberArray(d.boundary, "%.3f", xyz);
  out += ",\"boundary_probe\":" + numberArray(d.boundaryProbe, "%.0f", scalar);
  out += ",\"mesh\":" + (s.mesh ? meshJson(*s.mesh) : std::string("null")) + "}";
  return out;
}

// "</" inside an inline script would end it; "<\/" means the same in JSON and in the HTML title.
std::string escapeForScript(std::string text) {
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.replace(at, 2, "<\\/");
  return text;
}

std::string escapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

// Replaces each marker once, in template order, without rescanning inserted text.
std::string fillTemplate(const std::string& page,
                         const std::vector<std::pair<std::string, std::string>>& fills) {
  std::string out;
  std::size_t from = 0;
  for (const auto& [marker, text] : fills) {
    const std::size_t at = page.find(marker, from);
    if (at == std::string::npos) throw Error("viewer.html lacks the marker " + marker);
    out.append(page, from, at - from);
    out += text;
    from = at + marker.size();
  }
  return out + page.substr(from);
}

}  // namespace

std::string viewPage(const ViewScene& scene, const ViewPageOptions& options) {
  if (options.maxPoints < 1) throw ParameterError("--max-points must be >= 1");
  const Decimated d = decimate(scene, options.maxPoints);
  return fillTemplate(viewer::viewerHtml(), {{"@TITLE@", escapeHtml(scene.title)},
                                             {"@DATA@", escapeForScript(dataJson(scene, d))},
                                             {"@THREE@", viewer::threeJs()},
                                             {"@VIEWER@", viewer::viewerJs()}});
}

}  // namespace csfa::cli
