#pragma once
// Typed errors. Bad input (files, parameters) throws InputError; the CLI turns it into one line on
// stderr and exit code 2. Everything else that throws is a bug or an environment failure.
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

namespace csfa {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Bad input supplied by the user: a file that cannot be read, a malformed mesh, an absurd parameter.
class InputError : public Error {
 public:
  using Error::Error;
};

// A mesh file or mesh that fails loading or validation; the message names the file and the defect.
class MeshError : public InputError {
 public:
  using InputError::InputError;
};

// An option outside its valid range. `option()` is the options-struct field at fault, by its key
// (e.g. "step", "kappa": the names run.json and the bindings use); front ends map it to their own
// spelling (the CLI prints "--step: ..."). Empty when no single option is to blame.
class ParameterError : public InputError {
 public:
  using InputError::InputError;
  // what() is "option: message".
  ParameterError(std::string option, const std::string& message)
      : InputError(option + ": " + message), option_(std::move(option)), detail_(message) {}
  const std::string& option() const { return option_; }
  const std::string& detail() const { return detail_; }  // the message without the option

 private:
  std::string option_, detail_;
};

// A number for an error message: %g with 6 significant digits (1e-320 stays 1e-320, 2/kappa stays
// readable), unlike std::to_string's fixed six decimals.
inline std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A failure inside a third-party library (Embree device errors, for instance).
class BackendError : public Error {
 public:
  using Error::Error;
};

}  // namespace csfa
