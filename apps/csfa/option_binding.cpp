#include "option_binding.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "csfa/error.h"
#include "csfa/io/parse.h"

namespace csfa::cli {

namespace {
std::set<std::string>& boundKeys() {
  static std::set<std::string> keys;
  return keys;
}

double number(const std::string& text, const std::string& key) {
  return parseNumbers(text, key, {1}, "a number")[0];
}

std::uint64_t wholeNumber(const std::string& text, const std::string& key) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw ParameterError(key, "'" + text + "' is not a whole number in [0, 18446744073709551615]");
  return v;
}

std::string shown(double v) { return std::isfinite(v) ? formatNumbers(&v, 1) : "none"; }
}  // namespace

std::string flagFor(const std::string& key) {
  std::string f = "--" + key;
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

bool isBoundKey(const std::string& key) { return boundKeys().count(key) > 0; }
void bindKeyOnly(const std::string& key) { boundKeys().insert(key); }

void OptionBinder::bind(const std::string& key, const std::string& help, const std::string& shownDefault,
                        std::function<void(const std::string&)> convert) {
  auto text = std::make_shared<std::string>();
  CLI::Option* opt = sub_.add_option(flagFor(key), *text, help);
  if (!shownDefault.empty()) opt->default_str(shownDefault);
  pending_.push_back({key, text, opt, std::move(convert)});
  boundKeys().insert(key);
}

void OptionBinder::apply() const {
  for (const Pending& p : pending_)
    if (p.option->count() > 0) p.convert(*p.text);
}

void convertOption(const std::string& key, double& v, const std::string& s) { v = number(s, key); }
void convertOption(const std::string& key, std::optional<double>& v, const std::string& s) {
  v = number(s, key);
}
void convertOption(const std::string& key, std::size_t& v, const std::string& s) { v = wholeNumber(s, key); }
void convertOption(const std::string&, std::string& v, const std::string& s) { v = s; }
void convertOption(const std::string& key, std::optional<Eigen::Vector3d>& v, const std::string& s) {
  v = parseVec3(s, key);
}
void convertOption(const std::string& key, std::optional<Aabb>& v, const std::string& s) {
  v = parseBox(s, key);
}
void convertOption(const std::string& key, std::optional<Eigen::Isometry3d>& v, const std::string& s) {
  v = parsePose(s, key);
}
void convertOption(const std::string& key, JointVector& v, const std::string& s) {
  const std::vector<double> n = parseNumbers(s, key, {1, 6}, "one number for every joint, or six");
  v = n.size() == 1 ? JointVector::Constant(n[0]) : JointVector(Eigen::Map<const JointVector>(n.data()));
}
void convertOption(const std::string&, AliasRule& v, const std::string& s) { v = parseAliasRule(s); }
void convertOption(const std::string&, std::optional<MemoryBackend>& v, const std::string& s) {
  v = parseMemoryBackend(s);
}
void convertOption(const std::string&, SensorSpec& v, const std::string& s) { v = parseSensorSpec(s); }
void convertOption(const std::string&, PlyFormat& v, const std::string& s) { v = parsePlyFormat(s); }
void convertOption(const std::string&, ProbeOrder& v, const std::string& s) { v = parseProbeOrder(s); }
void convertOption(const std::string& key, std::optional<Eigen::Vector4d>& v, const std::string& s) {
  const std::vector<double> n = parseNumbers(s, key, {4}, "U0,V0,U1,V1");
  v = Eigen::Vector4d(n[0], n[1], n[2], n[3]);
}
void convertOption(const std::string&, PlannerKind& v, const std::string& s) { v = parsePlannerKind(s); }
void convertOption(const std::string&, SplineForm& v, const std::string& s) { v = parseSplineForm(s); }

namespace {
// Binds "--key" to the field through convertOption.
template <class T>
std::function<void(const std::string&)> converter(const std::string& key, T& v) {
  return [&v, key](const std::string& s) { convertOption(key, v, s); };
}
}  // namespace

void OptionBinder::operator()(const std::string& key, double& v, const std::string& help) {
  bind(key, help, shown(v), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, std::optional<double>& v, const std::string& help) {
  bind(key, help, v ? shown(*v) : "", converter(key, v));
}
void OptionBinder::operator()(const std::string& key, bool& v, const std::string& help) {
  sub_.add_flag(flagFor(key), v, help);
  boundKeys().insert(key);
}
void OptionBinder::operator()(const std::string& key, std::size_t& v, const std::string& help) {
  bind(key, help, std::to_string(v), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, std::string& v, const std::string& help) {
  bind(key, help, v, converter(key, v));
}
void OptionBinder::operator()(const std::string& key, std::optional<Eigen::Vector3d>& v,
                              const std::string& help) {
  bind(key, help, "", converter(key, v));
}
void OptionBinder::operator()(const std::string& key, std::optional<Aabb>& v, const std::string& help) {
  bind(key, help, "", converter(key, v));
}
void OptionBinder::operator()(const std::string& key, std::optional<Eigen::Isometry3d>& v,
                              const std::string& help) {
  bind(key, help, "", converter(key, v));
}
void OptionBinder::operator()(const std::string& key, JointVector& v, const std::string& help) {
  bind(key, help, formatNumbers(v.data(), 6), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, AliasRule& v, const std::string& help) {
  bind(key, help, toString(v), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, ProbeOrder& v, const std::string& help) {
  bind(key, help, toString(v), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, std::optional<MemoryBackend>& v,
                              const std::string& help) {
  bind(key, help, v ? toString(*v) : "", converter(key, v));
}
void OptionBinder::operator()(const std::string& key, std::optional<Eigen::Vector4d>& v,
                              const std::string& help) {
  bind(key, help, "", converter(key, v));
}
void OptionBinder::operator()(const std::string& key, PlannerKind& v, const std::string& help) {
  bind(key, help, toString(v), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, SplineForm& v, const std::string& help) {
  bind(key, help, toString(v), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, SensorSpec& v, const std::string& help) {
  bind(key, help, toString(v), converter(key, v));
}
void OptionBinder::operator()(const std::string& key, PlyFormat& v, const std::string& help) {
  bind(key, help, toString(v), converter(key, v));
}

void OptionAssigner::operator()(const std::string& key, bool& v, const std::string&) {
  if (key != key_) return;
  found_ = true;
  if (!value_.is_boolean()) throw ParameterError(key, "a flag takes true or false, not " + value_.dump());
  // A command line can only switch a flag on, so an assigned false must be the default.
  if (v && !value_.get<bool>()) throw ParameterError(key, "is on by default and cannot be switched off");
  v = value_.get<bool>();
}

std::string OptionAssigner::commandLineText(const std::string& key, const nlohmann::ordered_json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number()) return value.dump();
  if (value.is_array() && !value.empty()) {
    std::string text;
    for (const auto& x : value) {
      if (!x.is_number()) throw ParameterError(key, "a list value holds numbers only, not " + x.dump());
      text += (text.empty() ? "" : ",") + x.dump();
    }
    return text;
  }
  throw ParameterError(key, "takes a string, a number or a list of numbers, not " + value.dump());
}

nlohmann::json OptionsJson::toJson(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}
nlohmann::json OptionsJson::toJson(const Aabb& v) {
  return nlohmann::json::array({v.min.x(), v.min.y(), v.min.z(), v.max.x(), v.max.y(), v.max.z()});
}
nlohmann::json OptionsJson::toJson(const Eigen::Isometry3d& v) {
  const Eigen::AngleAxisd r(v.linear());
  const Eigen::Vector3d rv = r.angle() * r.axis();
  const Eigen::Vector3d t = v.translation();
  return nlohmann::json::array({t.x(), t.y(), t.z(), rv.x(), rv.y(), rv.z()});
}
nlohmann::json OptionsJson::toJson(const JointVector& v) {
  return nlohmann::json(std::vector<double>(v.data(), v.data() + 6));
}
nlohmann::json OptionsJson::toJson(AliasRule v) { return toString(v); }
nlohmann::json OptionsJson::toJson(ProbeOrder v) { return toString(v); }
nlohmann::json OptionsJson::toJson(MemoryBackend v) { return toString(v); }

}  // namespace csfa::cli
