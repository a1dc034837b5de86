// csfa view as a user runs it: a self-contained page (no network references), byte-identical for the same
// scan, colour metrics that mean what they say, decimation said on the page, one-line errors.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "support/fixtures.h"

namespace csfa {
namespace {

namespace fs = std::filesystem;

struct ViewRun {
  int code = -1;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

ViewRun csfa(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string(CSFA_CLI_PATH) + " " + args + " >/dev/null 2>" + err.string();
  const int status = std::system(cmd.c_str());
  return {WEXITSTATUS(status), slurp(err)};
}

// Places where a page would load something over the network: script/img/link/iframe sources, CSS
// url(), ES imports and fetches of absolute or protocol-relative URLs. (Plain "http://" text is fine:
// three.js names the XHTML namespace "http://www.w3.org/1999/xhtml" without loading it.)
std::vector<std::string> networkReferences(const std::string& html) {
  static const std::regex load(
      R"re((\b(src|href|action|poster|data)\s*=\s*["']?\s*(https?:)?//)|(url\(\s*["']?\s*(https?:)?//)|)re"
      R"re((\bimport\s*\(?\s*["'](https?:)?//)|(\bfrom\s*["'](https?:)?//)|(\bfetch\s*\(\s*["'](https?:)?//))re",
      std::regex::icase);
  std::vector<std::string> found;
  // Scanned line by line: std::regex recursion over one 800 kB line of minified code is too deep.
  std::stringstream lines(html);
  for (std::string line; std::getline(lines, line);) {
    for (std::size_t at = 0; at < line.size(); at += 4096) {
      const std::string window = line.substr(at, 4096 + 64);
      std::smatch m;
      if (std::regex_search(window, m, load)) found.push_back(m.str());
    }
  }
  // A <script> or <link> tag that names an external file at all.
  static const std::regex tag(R"re(<(script|link)\b[^>]*\b(src|href)\s*=)re", std::regex::icase);
  for (std::size_t at = html.find('<'); at != std::string::npos; at = html.find('<', at + 1)) {
    const std::string head = html.substr(at, 200);
    std::smatch m;
    if (std::regex_search(head, m, tag) && m.position(0) == 0) found.push_back(m.str());
  }
  return found;
}

class View : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::freshTempDir("view"));
    const ViewRun scan =
        csfa("scan --piece flat_plate --step 6 --kappa 0 --quiet --out " + (*dir_ / "plate").string(), *dir_);
    ASSERT_EQ(scan.code, 0) << scan.err;
    // Points only: no path, no run.json, hence no part.
    fs::create_directories(*dir_ / "bare");
    fs::copy_file(scanDir() / "points.ply", *dir_ / "bare" / "points.ply");
  }
  static void TearDownTestSuite() { delete dir_; }
  static fs::path scanDir() { return *dir_ / "plate"; }
  static fs::path* dir_;
};
fs::path* View::dir_ = nullptr;

TEST(ViewNetwork, CheckerFindsExternalLoads) {
  EXPECT_FALSE(networkReferences("<script src=\"https://cdn.example/three.js\"></script>").empty());
  EXPECT_FALSE(networkReferences("<link rel=stylesheet href=//cdn.example/a.css>").empty());
  EXPECT_FALSE(networkReferences("import * as T from 'https://cdn.example/three.module.js';").empty());
  EXPECT_FALSE(networkReferences("<script src=\"three.js\"></script>").empty());
  EXPECT_TRUE(networkReferences("createElementNS(\"http://www.w3.org/1999/xhtml\",s)").empty());
}

TEST_F(View, PageIsSelfContained) {
  const fs::path page = *dir_ / "self.html";
  ASSERT_EQ(csfa("view " + scanDir().string() + " --out " + page.string() + " --quiet", *dir_).code, 0);
  const std::string html = slurp(page);
  EXPECT_EQ(networkReferences(html), std::vector<std::string>{});
  EXPECT_NE(html.find("OrbitControls"), std::string::npos) << "three.js is not inlined";
  EXPECT_NE(html.find("\"mesh_name\":\"piece:flat_plate\""), std::string::npos) << "run.json's part not used";
  EXPECT_FALSE(fs::exists(page.string() + ".partial"));
}

TEST_F(View, SameScanGivesByteIdenticalPage) {
  const fs::path a = *dir_ / "a.html", b = *dir_ / "b.html";
  for (const auto& p : {a, b})
    ASSERT_EQ(csfa("view " + scanDir().string() + " --color error --out " + p.string(), *dir_).code, 0);
  EXPECT_EQ(slurp(a), slurp(b));
}

// The colour range (2nd-98th percentile) of a metric in the page, and whether it is the one shown first:
// about d between raster neighbours, about the sensor noise (sigma 0.01 mm) for the distance to the part,
// and the index range for discovery order.
struct MetricInPage {
  double lo = NAN, hi = NAN;
  bool first = false;
  bool present = false;
};
MetricInPage metricIn(const std::string& html, const std::string& key) {
  MetricInPage m;
  const std::size_t list = html.find("\"metrics\":[");
  const std::size_t at = html.find("{\"key\":\"" + key + "\"", list);
  if (list == std::string::npos || at == std::string::npos) return m;
  m.present = true;
  m.first = at == list + std::string("\"metrics\":[").size();
  const std::size_t range = html.find("\"range\":[", at);
  std::sscanf(html.c_str() + range + std::string("\"range\":[").size(), "%lf,%lf", &m.lo, &m.hi);
  return m;
}

TEST_F(View, ColourMetricsMeanWhatTheySay) {
  const fs::path page = *dir_ / "metric.html";
  const std::string base = "view " + scanDir().string() + " --quiet --out " + page.string();
  ASSERT_EQ(csfa(base + " --color nn", *dir_).code, 0);
  std::string html = slurp(page);
  const MetricInPage nn = metricIn(html, "nn");
  EXPECT_TRUE(nn.first);
  EXPECT_NEAR(nn.lo, 6.0, 0.2);
  EXPECT_NEAR(nn.hi, 6.0, 0.2);
  EXPECT_GT(nn.hi - nn.lo, 0.25) << "a near-constant metric is shown on a range of at least 5 %";
  const MetricInPage error = metricIn(html, "error");  // run.json names the piece
  ASSERT_TRUE(error.present);
  EXPECT_FALSE(error.first);
  EXPECT_GE(error.lo, 0.0);
  EXPECT_LT(error.hi, 0.05);
  ASSERT_EQ(csfa(base + " --color order", *dir_).code, 0);
  html = slurp(page);
  const MetricInPage order = metricIn(html, "order");
  EXPECT_TRUE(order.first);
  EXPECT_GT(order.hi - order.lo, 500.0);
  ASSERT_EQ(csfa("view " + (*dir_ / "bare").string() + " --quiet --out " + page.string(), *dir_).code, 0);
  EXPECT_FALSE(metricIn(slurp(page), "error").present) << "no part, no point error";
}

TEST_F(View, LargeScanIsDecimatedAndSaysSo) {
  const fs::path page = *dir_ / "small.html";
  ASSERT_EQ(
      csfa("view " + scanDir().string() + " --quiet --max-points 100 --out " + page.string(), *dir_).code, 0);
  const std::string html = slurp(page);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      html, m, std::regex(R"(Decimated for a smooth browser view: showing (\d+) of (\d+) points)")));
  EXPECT_LE(std::stoul(m[1]), 100u);
  EXPECT_GE(std::stoul(m[1]), 50u);
  EXPECT_GT(std::stoul(m[2]), 100u);
  const fs::path full = *dir_ / "full.html";
  ASSERT_EQ(csfa("view " + scanDir().string() + " --quiet --out " + full.string(), *dir_).code, 0);
  EXPECT_NE(slurp(full).find("\"decimation_note\":\"\""), std::string::npos);
}

TEST_F(View, BadInputIsOneLineAndExitTwo) {
  const fs::path empty = *dir_ / "empty";
  fs::create_directories(empty);
  const fs::path broken = *dir_ / "broken";
  fs::create_directories(broken);
  fs::copy_file(scanDir() / "points.ply", broken / "points.ply", fs::copy_options::overwrite_existing);
  std::ofstream(broken / "path.csv") << "index,target_x,target_y,target_z,result\n0,1,2,x,surface\n";
  const fs::path badPly = *dir_ / "badply";
  fs::create_directories(badPly);
  std::ofstream(badPly / "points.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n1 2\n";
  const fs::path badRun = *dir_ / "badrun";
  fs::create_directories(badRun);
  fs::copy_file(scanDir() / "points.ply", badRun / "points.ply", fs::copy_options::overwrite_existing);
  std::ofstream(badRun / "run.json") << "{\"mesh\": ";
  const fs::path bare = *dir_ / "bare";
  const std::string out = " --out " + (*dir_ / "x.html").string();
  const std::vector<std::string> cases = {
      "view " + empty.string() + out,                                   // no points.ply
      "view " + (*dir_ / "nowhere").string() + out,                     // no folder
      "view " + broken.string() + out,                                  // malformed path.csv
      "view " + badPly.string() + out,                                  // malformed points.ply
      "view " + badRun.string() + out,                                  // malformed run.json
      "view " + scanDir().string() + " --out /nonexistent/dir/x.html",  // unwritable --out
      "view " + scanDir().string(),                                     // no --out
      "view " + scanDir().string() + out + " --scale 2",                // --scale without --mesh
      "view " + scanDir().string() + out + " --color height",           // unknown metric
      "view " + scanDir().string() + out + " --mesh " + (*dir_ / "no.stl").string(),  // missing mesh
      "view " + bare.string() + out + " --color error",                               // error metric, no part
  };
  for (const auto& args : cases) {
    const ViewRun r = csfa(args, *dir_);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(*dir_ / "x.html"));
  EXPECT_EQ(csfa("view " + bare.string() + out, *dir_).code, 0) << "points alone are a valid folder";
  EXPECT_FALSE(fs::exists("/nonexistent/dir/x.html.partial"));
}

}  // namespace
}  // namespace csfa
