#include "sweep_spec.h"

#include <cctype>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "csfa/error.h"
#include "csfa/meshes/test_pieces.h"
#include "option_binding.h"

namespace csfa::cli {

namespace fs = std::filesystem;

namespace {

struct KeyLister {
  std::set<std::string>& keys;
  template <class T>
  void operator()(const std::string& key, T&, const std::string&) {
    keys.insert(key);
  }
};

const std::set<std::string>& scanOptionKeys() {
  static const std::set<std::string> keys = [] {
    std::set<std::string> k;
    SimulatedScanOptions o;
    ScanFileOptions files;
    describeFields(o, KeyLister{k});
    describeFields(o.robot, KeyLister{k});
    describeFields(files, KeyLister{k});
    return k;
  }();
  return keys;
}

struct Axis {
  std::string key;  // "" for the part axis
  std::vector<nlohmann::ordered_json> values;
};

// The part axis: pieces by name, then meshes by absolute path (relative paths are from the current
// folder, as for `csfa scan --mesh`). Rewrites the spec's lists to what it resolved.
void addParts(nlohmann::ordered_json& spec, const std::string& key, Axis& parts) {
  for (auto& v : spec[key]) {
    if (!v.is_string()) throw InputError("sweep spec: " + key + ": " + v.dump() + " is not a name");
    if (key == "pieces") {
      try {
        meshes::pieceInfo(v.get<std::string>());
      } catch (const InputError& e) {
        throw InputError("sweep spec: pieces: " + std::string(e.what()));
      }
      parts.values.push_back({{"piece", v}});
    } else {
      v = fs::absolute(v.get<std::string>()).lexically_normal().string();
      parts.values.push_back({{"mesh", v}});
    }
  }
}

std::vector<Axis> axesOf(nlohmann::ordered_json& spec) {
  if (!spec.is_object()) throw InputError("sweep spec: not a JSON object");
  std::vector<Axis> axes;
  int partAxis = -1;
  for (auto it = spec.begin(); it != spec.end(); ++it) {
    const std::string& key = it.key();
    const bool part = key == "pieces" || key == "meshes";
    if (!part && !scanOptionKeys().count(key))
      throw InputError("sweep spec: unknown key '" + key +
                       "' (not a csfa scan option, \"pieces\" or \"meshes\")");
    if (!it->is_array())
      throw InputError("sweep spec: " + key + ": the value must be a list, not " + it->dump());
    if (it->empty()) throw InputError("sweep spec: " + key + ": empty list, so the product is empty");
    if (part && partAxis < 0) {
      partAxis = int(axes.size());
      axes.push_back({});
    }
    if (part) {
      addParts(spec, key, axes[partAxis]);
    } else {
      axes.push_back({key, std::vector<nlohmann::ordered_json>(it->begin(), it->end())});
    }
  }
  if (partAxis < 0) throw InputError("sweep spec: no parts: give \"pieces\" and/or \"meshes\"");
  return axes;
}

std::string slug(const std::string& text) {
  std::string s;
  for (char c : text) s += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ? c : '-';
  return s;
}

std::string folderName(const SpecCase& c) {
  char index[32];
  std::snprintf(index, sizeof index, "%04zu", c.index);
  std::string name = std::string(index) + "_" +
                     slug(c.mesh.piece.empty() ? fs::path(c.mesh.file).stem().string() : c.mesh.piece);
  for (const SweepSetting& s : c.settings)
    name += "_" + slug(s.key) + "-" +
            slug(s.value.is_boolean() ? s.value.dump() : OptionAssigner::commandLineText(s.key, s.value));
  return name.substr(0, 160);
}

void applySetting(SpecCase& c, const SweepSetting& s) {
  OptionAssigner assign(s.key, s.value);
  describeFields(c.options, assign);
  describeFields(c.options.robot, assign);
  describeFields(c.files, assign);
}

SpecCase makeCase(const std::vector<Axis>& axes, std::size_t index) {
  SpecCase c;
  c.index = index;
  std::vector<std::size_t> pick(axes.size());
  for (std::size_t a = axes.size(), rest = index; a-- > 0;) {
    pick[a] = rest % axes[a].values.size();
    rest /= axes[a].values.size();
  }
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const nlohmann::ordered_json& v = axes[a].values[pick[a]];
    if (axes[a].key.empty()) {
      if (v.contains("piece"))
        c.mesh.piece = v["piece"].get<std::string>();
      else
        c.mesh.file = v["mesh"].get<std::string>();
    } else {
      c.settings.push_back({axes[a].key, v});
      applySetting(c, c.settings.back());
    }
  }
  validate(c.options);
  c.folder = folderName(c);
  return c;
}

}  // namespace

SweepPlan planSweep(const nlohmann::ordered_json& given) {
  SweepPlan plan;
  plan.spec = given;
  const std::vector<Axis> axes = axesOf(plan.spec);
  std::size_t count = 1;
  for (const Axis& a : axes) {
    if (!a.key.empty()) plan.optionKeys.push_back(a.key);
    if (count > (std::size_t{1} << 32) / a.values.size())
      throw InputError("sweep spec: more than 2^32 cases");
    count *= a.values.size();
  }
  try {
    for (std::size_t i = 0; i < count; ++i) plan.cases.push_back(makeCase(axes, i));
  } catch (const ParameterError& e) {
    throw InputError("sweep spec: " + std::string(e.what()));
  }
  return plan;
}

SweepPlan readSweepSpec(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open sweep spec");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::ordered_json spec;
  try {
    spec = nlohmann::ordered_json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    std::string what = e.what();
    throw InputError(file.string() + ": malformed JSON: " + what.substr(what.find(' ') + 1));
  }
  try {
    return planSweep(spec);
  } catch (const InputError& e) {
    throw InputError(file.string() + ": " + e.what());
  }
}

std::vector<std::string> scanArguments(const SpecCase& c, const fs::path& out) {
  std::vector<std::string> args{"scan"};
  if (c.mesh.piece.empty())
    args.insert(args.end(), {"--mesh", c.mesh.file});
  else
    args.insert(args.end(), {"--piece", c.mesh.piece});
  for (const SweepSetting& s : c.settings) {
    if (s.value.is_boolean()) {
      if (s.value.get<bool>()) args.push_back(flagFor(s.key));  // off is every flag's default
    } else {
      args.insert(args.end(), {flagFor(s.key), OptionAssigner::commandLineText(s.key, s.value)});
    }
  }
  args.insert(args.end(), {"--out", out.string(), "--quiet"});
  return args;
}

nlohmann::json optionsJson(const SpecCase& c) {
  nlohmann::json options = nlohmann::json::object();
  SimulatedScanOptions o = c.options;
  ScanFileOptions files = c.files;
  describeFields(o, OptionsJson(options));
  describeFields(o.robot, OptionsJson(options));
  describeFields(files, OptionsJson(options));
  return options;
}

std::string shellQuote(const std::string& word) {
  const bool safe =
      !word.empty() &&
      word.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-.,/:=+@%") ==
          std::string::npos;
  if (safe) return word;
  std::string q = "'";
  for (char ch : word) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

}  // namespace csfa::cli
