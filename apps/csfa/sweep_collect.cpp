#include "sweep_collect.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>

#include "csfa/error.h"
#include "csfa/io/scan_files.h"

namespace csfa::cli {

namespace fs = std::filesystem;

namespace {

std::string caseKey(const std::string& mesh, const nlohmann::json& options) {
  return mesh + "\n" + options.dump();
}

// Metrics flattened to "a.b.0" columns; strings quoted when they hold a comma or a quote.
void flatten(const nlohmann::json& v, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it)
      flatten(*it, prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) flatten(v[i], prefix + "." + std::to_string(i), out);
  } else {
    out.emplace_back(prefix, v.is_null() ? "" : v.is_string() ? v.get<std::string>() : v.dump());
  }
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

void addCell(std::string& line, const std::string& value) {
  line += ',';
  line += csvCell(value);
}

std::string settingText(const SweepSetting& s) {
  return s.value.is_string() ? s.value.get<std::string>() : s.value.dump();
}

struct Found {
  const SpecCase* c;
  std::string folder;
  nlohmann::json metrics, run;
};

std::string sweepCsv(const SweepPlan& plan, const std::vector<Found>& found) {
  std::vector<std::string> columns;
  std::set<std::string> seen;
  std::vector<std::map<std::string, std::string>> rows;
  for (const Found& f : found) {
    std::vector<std::pair<std::string, std::string>> cells;
    flatten(f.metrics, "", cells);
    rows.emplace_back(cells.begin(), cells.end());
    for (const auto& [k, v] : cells)
      if (seen.insert(k).second) columns.push_back(k);
  }
  std::string csv = "case,folder,part";
  for (const std::string& k : plan.optionKeys) addCell(csv, k);
  for (const std::string& k : columns) addCell(csv, k);
  csv += '\n';
  for (std::size_t r = 0; r < found.size(); ++r) {
    const SpecCase& c = *found[r].c;
    csv += std::to_string(c.index);
    addCell(csv, found[r].folder);
    addCell(csv, c.mesh.describe());
    for (const SweepSetting& s : c.settings) addCell(csv, settingText(s));
    for (const std::string& k : columns) addCell(csv, rows[r].count(k) ? rows[r][k] : std::string());
    csv += '\n';
  }
  return csv;
}

std::string timingsCsv(const std::vector<Found>& found) {
  std::string csv = "case,folder,scan_s,evaluate_s\n";
  for (const Found& f : found) {
    const nlohmann::json t = f.run.value("timing_s", nlohmann::json::object());
    csv += std::to_string(f.c->index) + "," + csvCell(f.folder) + "," +
           t.value("scan", nlohmann::json()).dump() + "," + t.value("evaluate", nlohmann::json()).dump() +
           "\n";
  }
  return csv;
}

nlohmann::ordered_json sweepJson(const SweepPlan& plan, const std::vector<Found>& found,
                                 const CollectReport& r) {
  nlohmann::ordered_json cases = nlohmann::ordered_json::array();
  for (const Found& f : found) {
    nlohmann::ordered_json settings = nlohmann::ordered_json::object();
    for (const SweepSetting& s : f.c->settings) settings[s.key] = s.value;
    cases.push_back({{"case", f.c->index},
                     {"folder", f.folder},
                     {"part", f.c->mesh.describe()},
                     {"settings", settings},
                     {"metrics", nlohmann::ordered_json::parse(f.metrics.dump())}});
  }
  return {{"spec", plan.spec},    {"cases", plan.cases.size()}, {"found", r.found},
          {"missing", r.missing}, {"duplicated", r.duplicated}, {"stray", r.stray},
          {"results", cases}};
}

}  // namespace

std::optional<nlohmann::json> readJsonFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

bool holdsCase(const fs::path& folder, const SpecCase& c) {
  if (!fs::exists(folder / "metrics.json")) return false;
  const std::optional<nlohmann::json> run = readJsonFile(folder / "run.json");
  return run && run->is_object() &&
         caseKey(run->value("mesh", ""), run->value("options", nlohmann::json())) ==
             caseKey(c.mesh.describe(), optionsJson(c));
}

CollectReport collectSweep(const fs::path& dir) {
  const fs::path specFile = dir / "sweep_spec.json";
  if (!fs::exists(specFile)) throw InputError(dir.string() + ": no sweep_spec.json, not a sweep folder");
  const SweepPlan plan = readSweepSpec(specFile);
  std::map<std::string, std::size_t> byKey;
  for (const SpecCase& c : plan.cases) byKey.emplace(caseKey(c.mesh.describe(), optionsJson(c)), c.index);

  CollectReport report;
  report.cases = plan.cases.size();
  std::vector<std::vector<Found>> held(plan.cases.size());
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && e.path().filename().string().front() != '.') folders.push_back(e.path());
  std::sort(folders.begin(), folders.end());
  for (const fs::path& f : folders) {
    const auto run = readJsonFile(f / "run.json");
    const auto metrics = readJsonFile(f / "metrics.json");
    if (!run || !metrics || !run->is_object()) continue;
    const auto it = byKey.find(caseKey(run->value("mesh", ""), run->value("options", nlohmann::json())));
    if (it == byKey.end()) {
      report.stray.push_back(f.filename().string());
      continue;
    }
    held[it->second].push_back({&plan.cases[it->second], f.filename().string(), *metrics, *run});
  }
  std::vector<Found> found;
  for (const SpecCase& c : plan.cases) {
    const auto& h = held[c.index];
    if (h.empty()) report.missing.push_back(c.folder);
    if (h.size() > 1) report.duplicated.push_back(c.folder);
    if (!h.empty()) found.push_back(h.front());
  }
  report.found = found.size();
  writeText(dir / "sweep.csv", sweepCsv(plan, found));
  writeText(dir / "sweep_timings.csv", timingsCsv(found));
  writeText(dir / "sweep.json", sweepJson(plan, found, report).dump(2) + "\n");
  return report;
}

}  // namespace csfa::cli
