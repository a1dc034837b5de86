#pragma once
// Typed errors. Bad input (files, parameters) throws InputError; the CLI turns it into one line on
// stderr and exit code 2. Everything else that throws is a bug or an environment failure.
#include <stdexcept>
#include <string>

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

// An option outside its valid range; the message names the option and the range.
class ParameterError : public InputError {
 public:
  using InputError::InputError;
};

// A failure inside a third-party library (Embree device errors, for instance).
class BackendError : public Error {
 public:
  using Error::Error;
};

}  // namespace csfa
