#include "csfa/io/scan_files.h"

#include <cstdint>
#include <charconv>
#include <cstdio>
#include <string_view>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "csfa/error.h"

namespace csfa {

namespace {

// Buffered text output with "%.6f" numbers via std::to_chars (correctly rounded like printf, an order
// of magnitude faster, and locale-free). Flushes every 1 MiB so large scans never hold a whole file.
class TextSink {
 public:
  explicit TextSink(const std::filesystem::path& path) : path_(path), out_(path, std::ios::binary) {
    if (!out_) throw InputError(path.string() + ": cannot open for writing");
    buf_.reserve(kChunk + 4096);
  }
  TextSink& operator<<(std::string_view s) {
    buf_.append(s);
    return maybeFlush();
  }
  TextSink& operator<<(char c) {
    buf_.push_back(c);
    return maybeFlush();
  }
  TextSink& number(double v) {
    char tmp[64];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v, std::chars_format::fixed, 6);
    buf_.append(tmp, r.ptr);
    return maybeFlush();
  }
  TextSink& integer(std::size_t v) {
    char tmp[32];
    const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ptr);
    return maybeFlush();
  }
  TextSink& vec3(const Eigen::Vector3d& v, char sep) {
    number(v.x()) << sep;
    number(v.y()) << sep;
    return number(v.z());
  }
  void close() {
    flush();
    out_.close();
    if (!out_) throw InputError(path_.string() + ": write failed");
  }

 private:
  static constexpr std::size_t kChunk = 1 << 20;
  TextSink& maybeFlush() {
    if (buf_.size() >= kChunk) flush();
    return *this;
  }
  void flush() {
    out_.write(buf_.data(), static_cast<std::streamsize>(buf_.size()));
    if (!out_) throw InputError(path_.string() + ": write failed");
    buf_.clear();
  }
  std::filesystem::path path_;
  std::ofstream out_;
  std::string buf_;
};

}  // namespace

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError(path.string() + ": cannot open for writing");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!out) throw InputError(path.string() + ": write failed");
}

void writePointCloudPly(const std::filesystem::path& path, const std::vector<Eigen::Vector3d>& points,
                        const std::vector<Eigen::Vector3d>& normals) {
  TextSink out(path);
  out << "ply\nformat ascii 1.0\ncomment csfa discovered surface points, mm\nelement vertex ";
  out.integer(points.size());
  out << "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float "
         "ny\nproperty float nz\nend_header\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    out.vec3(points[i], ' ') << ' ';
    out.vec3(i < normals.size() ? normals[i] : Eigen::Vector3d::Zero(), ' ') << '\n';
  }
  out.close();
}

std::vector<Eigen::Vector3d> readPointCloud(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open point cloud");
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) throw InputError(path.string() + ": not a PLY file");
  std::string format;
  std::size_t count = 0;
  std::vector<std::pair<std::string, std::string>> props;  // (type, name) of the vertex element
  bool inVertex = false, sawVertex = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      ls >> format;
    } else if (key == "element") {
      std::string name;
      ls >> name;
      inVertex = name == "vertex";
      if (inVertex) {
        if (!(ls >> count)) throw InputError(path.string() + ": malformed vertex element");
        sawVertex = true;
      } else if (!sawVertex) {
        throw InputError(path.string() + ": the vertex element must come first");
      }
    } else if (key == "property" && inVertex) {
      std::string type, name;
      ls >> type;
      if (type == "list") throw InputError(path.string() + ": list property in the vertex element");
      ls >> name;
      props.emplace_back(type, name);
    } else if (key == "end_header") {
      break;
    }
  }
  if (!sawVertex) throw InputError(path.string() + ": no vertex element");
  int ix = -1, iy = -1, iz = -1;
  for (int i = 0; i < int(props.size()); ++i) {
    if (props[i].second == "x") ix = i;
    if (props[i].second == "y") iy = i;
    if (props[i].second == "z") iz = i;
  }
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(path.string() + ": vertices lack x, y or z");
  auto size = [&](const std::string& t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    throw InputError(path.string() + ": unknown PLY type '" + t + "'");
  };
  // A header may claim any count: check it against what the file can hold before allocating.
  {
    const auto here = in.tellg();
    in.seekg(0, std::ios::end);
    const auto left = static_cast<std::uint64_t>(in.tellg() - here);
    in.seekg(here);
    if (count > left / 2 + 1)
      throw InputError(path.string() + ": header claims " + std::to_string(count) + " vertices, more than the file holds");
  }
  std::vector<Eigen::Vector3d> pts(count);
  if (format == "ascii") {
    std::vector<double> v(props.size());
    std::string token;
    for (std::size_t i = 0; i < count; ++i) {
      for (auto& x : v) {
        if (!(in >> token)) throw InputError(path.string() + ": truncated at vertex " + std::to_string(i));
        char* end = nullptr;
        x = std::strtod(token.c_str(), &end);
        if (end != token.c_str() + token.size())
          throw InputError(path.string() + ": '" + token + "' is not a number at vertex " + std::to_string(i));
      }
      pts[i] = {v[ix], v[iy], v[iz]};
    }
  } else if (format == "binary_little_endian") {
    std::vector<int> off(props.size() + 1, 0);
    for (std::size_t i = 0; i < props.size(); ++i) off[i + 1] = off[i] + size(props[i].first);
    std::vector<char> rec(off.back());
    auto get = [&](int i) -> double {
      const std::string& t = props[i].first;
      const char* p = rec.data() + off[i];
      if (t == "float" || t == "float32") { float f; std::memcpy(&f, p, 4); return f; }
      if (t == "double" || t == "float64") { double d; std::memcpy(&d, p, 8); return d; }
      throw InputError(path.string() + ": coordinates must be float or double");
    };
    for (std::size_t i = 0; i < count; ++i) {
      if (!in.read(rec.data(), static_cast<std::streamsize>(rec.size())))
        throw InputError(path.string() + ": truncated at vertex " + std::to_string(i));
      pts[i] = {get(ix), get(iy), get(iz)};
    }
  } else {
    throw InputError(path.string() + ": unsupported PLY format '" + format + "'");
  }
  for (std::size_t i = 0; i < count; ++i)
    if (!pts[i].allFinite()) throw InputError(path.string() + ": non-finite coordinate at vertex " + std::to_string(i));
  return pts;
}

void writePathCsv(const std::filesystem::path& path, const ScanResult& scan) {
  TextSink out(path);
  out << "index,target_x,target_y,target_z,result,measured_x,measured_y,measured_z\n";
  for (std::size_t i = 0; i < scan.probes.size(); ++i) {
    const ProbeRecord& p = scan.probes[i];
    out.integer(i) << ',';
    out.vec3(p.target, ',') << ',';
    if (p.outcome == ProbeOutcome::Surface) {
      out << "surface,";
      out.vec3(p.measured, ',') << '\n';
    } else {
      out << "boundary,,,\n";
    }
  }
  out.close();
}

void writePathPly(const std::filesystem::path& path, const ScanResult& scan) {
  const std::size_t n = scan.probes.size();
  TextSink out(path);
  out << "ply\nformat ascii 1.0\ncomment csfa probe sequence: sensor targets joined in probe order, mm\n"
         "element vertex ";
  out.integer(n);
  out << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar "
         "green\nproperty uchar blue\nelement edge ";
  out.integer(n > 0 ? n - 1 : 0);
  out << "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (const ProbeRecord& p : scan.probes) {
    out.vec3(p.target, ' ');
    out << (p.outcome == ProbeOutcome::Surface ? " 255 220 0\n" : " 255 0 0\n");  // yellow path, red boundary
  }
  for (std::size_t i = 1; i < n; ++i) {
    out.integer(i - 1) << ' ';
    out.integer(i) << '\n';
  }
  out.close();
}

namespace {
// Names of the files the previous run put in a folder, so that a rerun replaces exactly those.
constexpr const char* kManifest = ".csfa-files";
}  // namespace

StagedFolder::StagedFolder(std::filesystem::path final) {
  namespace fs = std::filesystem;
  if (final.empty()) throw ParameterError("--out: no output folder given");
  std::error_code ec;
  // "out/", "." and "a/../b" all name a folder: normalise so that the staging folder is a sibling.
  fs::path normal = fs::absolute(final).lexically_normal();
  if (!normal.has_filename()) normal = normal.parent_path();  // "out/" -> "out"
  final_ = fs::weakly_canonical(normal, ec);
  if (ec) throw InputError("--out: cannot resolve " + final.string() + ": " + ec.message());
  if (!final_.has_filename() || final_ == final_.root_path())
    throw ParameterError("--out: " + final.string() + " is not a folder csfa can write into");
  const fs::path parent = final_.parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError("--out: cannot create " + parent.string() + ": " + ec.message());
  if (fs::exists(final_) && !fs::is_directory(final_))
    throw InputError("--out: " + final.string() + " exists and is not a folder");
  // Only an earlier csfa output (it has run.json) or an empty folder may be written into.
  if (fs::is_directory(final_) && !fs::is_empty(final_) && !fs::exists(final_ / "run.json"))
    throw InputError("--out: " + final.string() + " is a non-empty folder that is not a csfa output folder");
  staging_ = parent / ("." + final_.filename().string() + ".partial");
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw InputError("--out: cannot create " + staging_.string() + ": " + ec.message());
}

StagedFolder::~StagedFolder() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(staging_, ec);
  }
}

void StagedFolder::commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(final_)) {
    std::string manifest;
    for (const auto& e : fs::directory_iterator(staging_)) manifest += e.path().filename().string() + "\n";
    writeText(staging_ / kManifest, manifest);
    fs::rename(staging_, final_, ec);
    if (ec) throw InputError("--out: cannot move results into " + final_.string() + ": " + ec.message());
    committed_ = true;
    return;
  }
  // Rerun into an earlier output folder: remove what the earlier run wrote, move the new files in, and
  // leave anything else the user put there alone.
  {
    std::ifstream in(final_ / kManifest);
    std::string name;
    while (std::getline(in, name))
      if (!name.empty() && name.find('/') == std::string::npos) fs::remove(final_ / name, ec);
  }
  std::string manifest;
  for (const auto& e : fs::directory_iterator(staging_)) {
    const std::string name = e.path().filename().string();
    fs::remove_all(final_ / name, ec);
    fs::rename(e.path(), final_ / name, ec);
    if (ec) throw InputError("--out: cannot move " + name + " into " + final_.string() + ": " + ec.message());
    manifest += name + "\n";
  }
  writeText(final_ / kManifest, manifest);
  fs::remove_all(staging_, ec);
  committed_ = true;
}

}  // namespace csfa
