#pragma once
// The CLI's side of "options in one place": the library's options structs list their fields once
// (describeFields in scan/planner_setup.h, scan/simulated_scan.h, robot/robot_setup.h), with their
// defaults in-struct. OptionBinder turns each field into a flag ("--key", '_' as '-') whose help shows
// the struct's default, and after parsing converts what was given with the library's one strict parser
// (io/parse.h). OptionsJson writes the same fields into run.json. Neither knows any option by name.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "csfa/geometry/aabb.h"
#include "csfa/io/ply_format.h"
#include "csfa/memory/visited_memory.h"
#include "csfa/planner/csfa.h"
#include "csfa/planner/spline_planner.h"
#include "csfa/robot/ur10e.h"
#include "csfa/scan/planner_setup.h"
#include "csfa/sensor/sensor_model.h"

namespace csfa::cli {

// Seeds are std::uint64_t and counts std::size_t: one overload serves both here.
static_assert(std::is_same_v<std::size_t, std::uint64_t>);

std::string flagFor(const std::string& key);  // "auto_leaf" -> "--auto-leaf"
// Keys bound on the command line being run, so that an error naming one can be shown as its flag.
bool isBoundKey(const std::string& key);
// A plain option (added with CLI11 directly) whose library errors name it by `key`: shown as its flag
// too (eval's --rim-band is the coverage's "rim_band").
void bindKeyOnly(const std::string& key);

// The conversions behind "--key TEXT", callable on any text (a sweep SPEC's values use them too);
// each throws ParameterError naming the key.
void convertOption(const std::string& key, double& v, const std::string& text);
void convertOption(const std::string& key, std::optional<double>& v, const std::string& text);
void convertOption(const std::string& key, std::size_t& v, const std::string& text);
void convertOption(const std::string& key, std::string& v, const std::string& text);
void convertOption(const std::string& key, std::optional<Eigen::Vector3d>& v, const std::string& text);
void convertOption(const std::string& key, std::optional<Aabb>& v, const std::string& text);
void convertOption(const std::string& key, std::optional<Eigen::Isometry3d>& v, const std::string& text);
void convertOption(const std::string& key, JointVector& v, const std::string& text);
void convertOption(const std::string& key, AliasRule& v, const std::string& text);
void convertOption(const std::string& key, std::optional<MemoryBackend>& v, const std::string& text);
void convertOption(const std::string& key, SensorSpec& v, const std::string& text);
void convertOption(const std::string& key, PlyFormat& v, const std::string& text);
void convertOption(const std::string& key, std::optional<Eigen::Vector4d>& v, const std::string& text);
void convertOption(const std::string& key, PlannerKind& v, const std::string& text);
void convertOption(const std::string& key, SplineForm& v, const std::string& text);
void convertOption(const std::string& key, ProbeOrder& v, const std::string& text);

class OptionBinder {
 public:
  explicit OptionBinder(CLI::App& sub) : sub_(sub) {}
  void operator()(const std::string& key, double& v, const std::string& help);
  void operator()(const std::string& key, std::optional<double>& v, const std::string& help);
  void operator()(const std::string& key, bool& v, const std::string& help);
  void operator()(const std::string& key, std::size_t& v, const std::string& help);
  void operator()(const std::string& key, std::string& v, const std::string& help);
  void operator()(const std::string& key, std::optional<Eigen::Vector3d>& v, const std::string& help);
  void operator()(const std::string& key, std::optional<Aabb>& v, const std::string& help);
  void operator()(const std::string& key, std::optional<Eigen::Isometry3d>& v, const std::string& help);
  void operator()(const std::string& key, JointVector& v, const std::string& help);
  void operator()(const std::string& key, AliasRule& v, const std::string& help);
  void operator()(const std::string& key, ProbeOrder& v, const std::string& help);
  void operator()(const std::string& key, std::optional<MemoryBackend>& v, const std::string& help);
  void operator()(const std::string& key, std::optional<Eigen::Vector4d>& v, const std::string& help);
  void operator()(const std::string& key, PlannerKind& v, const std::string& help);
  void operator()(const std::string& key, SplineForm& v, const std::string& help);
  void operator()(const std::string& key, SensorSpec& v, const std::string& help);
  void operator()(const std::string& key, PlyFormat& v, const std::string& help);
  // Converts every given value into its field; throws ParameterError naming the key.
  void apply() const;

 private:
  // Binds "--key" to a string; `convert` stores it into the field after parsing.
  void bind(const std::string& key, const std::string& help, const std::string& shown,
            std::function<void(const std::string&)> convert);
  CLI::App& sub_;
  struct Pending {
    std::string key;
    std::shared_ptr<std::string> text;
    CLI::Option* option;
    std::function<void(const std::string&)> convert;
  };
  std::vector<Pending> pending_;
};

// Writes each field as "key": value into a JSON object (null for an unset optional or an infinite limit).
class OptionsJson {
 public:
  explicit OptionsJson(nlohmann::json& out) : out_(out) {}
  template <class T>
  void operator()(const std::string& key, const T& v, const std::string&) {
    out_[key] = toJson(v);
  }

 private:
  template <class T>
  static nlohmann::json toJson(const std::optional<T>& v) {
    return v ? toJson(*v) : nlohmann::json();
  }
  static nlohmann::json toJson(double v) { return v; }
  static nlohmann::json toJson(bool v) { return v; }
  static nlohmann::json toJson(std::size_t v) { return v; }
  static nlohmann::json toJson(const std::string& v) { return v; }
  static nlohmann::json toJson(const Eigen::Vector3d& v);
  static nlohmann::json toJson(const Aabb& v);
  static nlohmann::json toJson(const Eigen::Isometry3d& v);  // [x, y, z, rx, ry, rz]
  static nlohmann::json toJson(const JointVector& v);
  static nlohmann::json toJson(AliasRule v);
  static nlohmann::json toJson(ProbeOrder v);
  static nlohmann::json toJson(MemoryBackend v);
  static nlohmann::json toJson(const Eigen::Vector4d& v) {
    return nlohmann::json::array({v(0), v(1), v(2), v(3)});
  }
  static nlohmann::json toJson(PlannerKind v) { return toString(v); }
  static nlohmann::json toJson(SplineForm v) { return toString(v); }
  static nlohmann::json toJson(const SensorSpec& v) { return toString(v); }
  static nlohmann::json toJson(PlyFormat v) { return toString(v); }
  nlohmann::json& out_;
};

// Sets the field named `key` from a JSON value exactly as "--key TEXT" would (the text is
// commandLineText(value)); a flag takes true or false. Visit the fields with describeFields, then
// found() tells whether `key` named one.
class OptionAssigner {
 public:
  OptionAssigner(std::string key, nlohmann::ordered_json value)
      : key_(std::move(key)), value_(std::move(value)) {}
  template <class T>
  void operator()(const std::string& key, T& v, const std::string&) {
    if (key != key_) return;
    found_ = true;
    convertOption(key, v, commandLineText(key, value_));
  }
  void operator()(const std::string& key, bool& v, const std::string&);
  bool found() const { return found_; }
  // A string as it is, a number in shortest round-trip digits, a list of numbers comma-separated.
  // Throws ParameterError naming the key for anything else.
  static std::string commandLineText(const std::string& key, const nlohmann::ordered_json& value);

 private:
  std::string key_;
  nlohmann::ordered_json value_;
  bool found_ = false;
};

}  // namespace csfa::cli
