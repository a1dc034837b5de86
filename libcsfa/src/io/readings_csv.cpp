#include "csfa/io/readings_csv.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <system_error>

#include "csfa/error.h"
#include "csfa/io/parse.h"
#include "csfa/io/scan_files.h"

namespace csfa {

namespace {
constexpr const char* kHeader =
    "index,origin_x,origin_y,origin_z,direction_x,direction_y,direction_z,result,point_x,point_y,point_z,"
    "normal_x,normal_y,normal_z";

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t comma = line.find(',', begin);
    fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (comma == std::string::npos) return fields;
    begin = comma + 1;
  }
}

Eigen::Vector3d vec3(const std::vector<std::string>& f, std::size_t at, const std::string& where) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const std::string& s = f[at + i];
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v[i]);
    if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v[i]))
      throw InputError(where + ": column " + std::to_string(at + i + 1) + " '" + s +
                       "' is not a finite number");
  }
  return v;
}

ReadingRecord parseLine(const std::string& line, const std::string& where) {
  const std::vector<std::string> f = splitCsv(line);
  if (f.size() != 14)
    throw InputError(where + ": expected 14 comma-separated columns, found " + std::to_string(f.size()));
  ReadingRecord r;
  r.pose.origin = vec3(f, 1, where);
  r.pose.axis = vec3(f, 4, where);
  if (!(r.pose.axis.norm() > 0.0)) throw InputError(where + ": the direction is zero");
  if (f[7] == "surface") {
    Measurement m{vec3(f, 8, where), vec3(f, 11, where)};
    if (!(m.normal.norm() > 0.0)) throw InputError(where + ": the normal is zero");
    r.reading = m;
  } else if (f[7] != "no_data") {
    throw InputError(where + ": result '" + f[7] + "' is neither surface nor no_data");
  }
  return r;
}
}  // namespace

void writeReadingsCsv(const std::filesystem::path& path, const std::vector<ReadingRecord>& log) {
  std::string s = std::string(kHeader) + "\n";
  s.reserve(log.size() * 200 + s.size());
  for (std::size_t i = 0; i < log.size(); ++i) {
    const ReadingRecord& r = log[i];
    s += std::to_string(i) + ',' + formatNumbers(r.pose.origin.data(), 3) + ',' +
         formatNumbers(r.pose.axis.data(), 3);
    if (r.reading)
      s += ",surface," + formatNumbers(r.reading->point.data(), 3) + ',' +
           formatNumbers(r.reading->normal.data(), 3);
    else
      s += ",no_data,,,,,,";
    s += '\n';
  }
  writeText(path, s);
}

std::vector<ReadingRecord> readReadingsCsv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the readings file");
  std::string line;
  if (!std::getline(in, line) || line.rfind("index,origin_x", 0) != 0)
    throw InputError(path.string() + ": line 1: not a readings.csv header (expected '" +
                     std::string(kHeader) + "')");
  std::vector<ReadingRecord> log;
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    log.push_back(parseLine(line, path.string() + ": line " + std::to_string(n)));
  }
  if (log.empty()) throw InputError(path.string() + ": holds no readings");
  return log;
}

}  // namespace csfa
