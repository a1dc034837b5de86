#include "raster_metrics.h"

namespace csfa::cli {

nlohmann::json rasterMetricsJson(const RasterPath& r, std::size_t points, double spacing,
                                 const std::optional<CoverageReport>& coverage) {
  const double d = spacing;
  nlohmann::json j;
  j["spacing_mm"] = d;
  j["direction"] = {r.direction.x(), r.direction.y(), r.direction.z()};
  j["direction_source"] = r.directionSource;
  j["points"] = points;
  j["waypoints"] = r.points.size();
  j["length_mm"] = r.length;
  j["rows"] = r.rows;
  j["segments"] = r.segments.size();
  j["parts"] = r.parts;
  j["charts"] = r.charts;
  j["jumps"] = r.jumps;
  j["jumps_length_mm"] = r.jumpLength;
  j["jump_share"] = r.length > 0 ? r.jumpLength / r.length : 0.0;
  j["max_spacing_mm"] = r.maxRowSpacing;
  j["points_reached"] = r.pointsReached;
  j["length_over_points_spacing"] = r.length / (double(points) * d);
  j["length_over_waypoints_spacing"] = r.points.empty() ? 0.0 : r.length / (double(r.points.size()) * d);
  // Null without a mesh, and when every sample lies in the rim band (as metrics.json's, scan_metrics.h).
  const bool counted = coverage && !coverage->countsNoSample();
  j["coverage"] = counted ? nlohmann::json(coverage->coverage) : nlohmann::json();
  j["coverage_raster"] = counted ? nlohmann::json(coverage->rasterCoverage) : nlohmann::json();
  return j;
}

}  // namespace csfa::cli
