#include "scan_options.h"

#include <pybind11/numpy.h>

#include <algorithm>
#include <set>

#include "csfa/error.h"
#include "csfa/io/parse.h"
#include "option_binding.h"

namespace py = pybind11;

namespace csfa::python {
namespace {

// Which keys there are, and which of them are flags (bool fields, given as True or False).
struct KeyList {
  std::vector<std::string> keys;
  std::set<std::string> flags;
  template <class T>
  void operator()(const std::string& key, T&, const std::string&) {
    keys.push_back(key);
    if constexpr (std::is_same_v<T, bool>) flags.insert(key);
  }
};

KeyList keyList() {
  SimulatedScanOptions o;
  KeyList list;
  describeFields(o, list);
  describeFields(o.robot, list);
  return list;
}

std::string scalarText(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (!py::isinstance<py::bool_>(v) && PyIndex_Check(v.ptr()))  // ints exactly, whatever their size
    return py::str(py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr())));
  if (!py::isinstance<py::bool_>(v) && PyNumber_Check(v.ptr())) {
    const double d = v.cast<double>();
    return formatNumbers(&d, 1);
  }
  throw ParameterError(
      key, "expected a number or a string, got " + std::string(py::str(py::type::of(v).attr("__name__"))));
}

// The text the flag would be given.
std::string optionText(const std::string& key, const py::handle& v) {
  const bool sequence =
      !py::isinstance<py::str>(v) && (py::isinstance<py::sequence>(v) || py::isinstance<py::array>(v));
  if (!sequence) return scalarText(key, v);
  std::string text;
  for (const py::handle item : v) {
    if (!text.empty()) text += ',';
    text += scalarText(key, item);
  }
  return text;
}

std::string flagText(const std::string& key, const py::handle& v) {
  static const py::handle numpyBool = py::object(py::module_::import("numpy").attr("bool_")).release();
  if (!py::isinstance<py::bool_>(v) && !py::isinstance(v, numpyBool))
    throw ParameterError(key, "expected True or False");
  return v.cast<bool>() ? "true" : "false";
}

[[noreturn]] void unknownKeyword(const std::string& function, const std::string& key, const KeyList& list) {
  std::string valid;
  for (const std::string& k : list.keys) valid += (valid.empty() ? "" : ", ") + k;
  throw py::type_error(function + "() got an unexpected keyword argument '" + key +
                       "'; the options are: " + valid);
}

}  // namespace

std::vector<std::string> optionKeys() { return keyList().keys; }

SimulatedScanOptions scanOptions(const py::dict& kwargs, const std::string& function) {
  const KeyList list = keyList();
  std::vector<std::string> args;  // CLI11 takes them last first
  for (const auto& [k, v] : kwargs) {
    const std::string key = py::str(k);
    if (std::find(list.keys.begin(), list.keys.end(), key) == list.keys.end())
      unknownKeyword(function, key, list);
    if (v.is_none()) continue;
    args.push_back(cli::flagFor(key) + "=" + (list.flags.count(key) ? flagText(key, v) : optionText(key, v)));
  }
  std::reverse(args.begin(), args.end());
  SimulatedScanOptions o;
  CLI::App app;
  cli::OptionBinder binder(app);
  describeFields(o, binder);
  describeFields(o.robot, binder);
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    throw InputError(e.what());
  }
  binder.apply();
  return o;
}

std::string scanDoc() {
  SimulatedScanOptions o;
  nlohmann::json defaults = nlohmann::json::object();
  describeFields(o, cli::OptionsJson(defaults));
  describeFields(o.robot, cli::OptionsJson(defaults));
  std::string doc =
      "Simulates a CSFA scan of `mesh` (what `csfa scan` runs). Keyword options are the flags of `csfa "
      "scan`\n"
      "by key ('--auto-leaf' is auto_leaf); values as numbers, sequences of numbers or the flag's text;\n"
      "None keeps the default. evaluate=False skips the ground-truth metrics. The scan releases the GIL.\n\n";
  auto line = [&](const std::string& key, auto&, const std::string& text) {
    const nlohmann::json& d = defaults[key];
    doc += "  " + key + (d.is_null() ? "" : " (default " + d.dump() + ")") + ": " + text + "\n";
  };
  describeFields(o, line);
  describeFields(o.robot, line);
  return doc;
}

void bindErrors(py::module_& m) {
  // Leaked on purpose: the types live as long as the interpreter, and the translator refers to them.
  static PyObject* error = py::exception<InputError>(m, "Error", PyExc_ValueError).release().ptr();
  static PyObject* parameterError = py::exception<ParameterError>(m, "ParameterError", error).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ParameterError& e) {
      py::object exc = py::reinterpret_borrow<py::object>(parameterError)(e.what());
      exc.attr("option") = e.option();
      exc.attr("detail") = e.detail();
      PyErr_SetObject(parameterError, exc.ptr());
    } catch (const InputError& e) {
      PyErr_SetString(error, e.what());
    }
  });
}

}  // namespace csfa::python
