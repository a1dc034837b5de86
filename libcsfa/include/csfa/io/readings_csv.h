#pragma once
// readings.csv: the sensor log of a scan (scan/record_replay.h), one line per reading:
//   index,origin_x,origin_y,origin_z,direction_x,direction_y,direction_z,result,
//   point_x,point_y,point_z,normal_x,normal_y,normal_z
// result is `surface` or `no_data` (the point and normal columns are then empty). Numbers are written
// with the shortest digits that read back to the same double, so a replay sees bit-identical readings.
// Line 0 is the reading at the operator's start placement. A log from real hardware may use any
// number of digits.
#include <filesystem>
#include <vector>

#include "csfa/scan/record_replay.h"

namespace csfa {

void writeReadingsCsv(const std::filesystem::path& path, const std::vector<ReadingRecord>& log);
// Throws InputError naming the file and line on anything malformed (wrong column count, a number that
// is not finite, an unknown result, a zero direction or normal).
std::vector<ReadingRecord> readReadingsCsv(const std::filesystem::path& path);

}  // namespace csfa
