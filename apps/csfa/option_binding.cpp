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

void OptionBinder::operator()(const std::string& key, double& v, const std::string& help) {
  bind(key, help, shown(v), [&v, key](const std::string& s) { v = number(s, key); });
}
void OptionBinder::operator()(const std::string& key, std::optional<double>& v, const std::string& help) {
  bind(key, help, v ? shown(*v) : "", [&v, key](const std::string& s) { v = number(s, key); });
}
void OptionBinder::operator()(const std::string& key, bool& v, const std::string& help) {
  sub_.add_flag(flagFor(key), v, help);
  boundKeys().insert(key);
}
void OptionBinder::operator()(const std::string& key, std::size_t& v, const std::string& help) {
  bind(key, help, std::to_string(v), [&v, key](const std::string& s) { v = wholeNumber(s, key); });
}
void OptionBinder::operator()(const std::string& key, std::string& v, const std::string& help) {
  bind(key, help, v, [&v](const std::string& s) { v = s; });
}
void OptionBinder::operator()(const std::string& key, std::optional<Eigen::Vector3d>& v,
                              const std::string& help) {
  bind(key, help, "", [&v, key](const std::string& s) { v = parseVec3(s, key); });
}
void OptionBinder::operator()(const std::string& key, std::optional<Aabb>& v, const std::string& help) {
  bind(key, help, "", [&v, key](const std::string& s) { v = parseBox(s, key); });
}
void OptionBinder::operator()(const std::string& key, std::optional<Eigen::Isometry3d>& v,
                              const std::string& help) {
  bind(key, help, "", [&v, key](const std::string& s) { v = parsePose(s, key); });
}
void OptionBinder::operator()(const std::string& key, JointVector& v, const std::string& help) {
  bind(key, help, formatNumbers(v.data(), 6), [&v, key](const std::string& s) {
    const std::vector<double> n = parseNumbers(s, key, {1, 6}, "one number for every joint, or six");
    v = n.size() == 1 ? JointVector::Constant(n[0]) : JointVector(Eigen::Map<const JointVector>(n.data()));
  });
}
void OptionBinder::operator()(const std::string& key, AliasRule& v, const std::string& help) {
  bind(key, help, toString(v), [&v](const std::string& s) { v = parseAliasRule(s); });
}
void OptionBinder::operator()(const std::string& key, ProbeOrder& v, const std::string& help) {
  bind(key, help, toString(v), [&v](const std::string& s) { v = parseProbeOrder(s); });
}
void OptionBinder::operator()(const std::string& key, std::optional<MemoryBackend>& v,
                              const std::string& help) {
  bind(key, help, v ? toString(*v) : "", [&v](const std::string& s) { v = parseMemoryBackend(s); });
}

void OptionBinder::operator()(const std::string& key, SensorSpec& v, const std::string& help) {
  bind(key, help, toString(v), [&v](const std::string& s) { v = parseSensorSpec(s); });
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
