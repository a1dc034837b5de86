#pragma once
// Python keyword arguments -> SimulatedScanOptions, from the same describeFields lists the CLI binds
// (scan/simulated_scan.h, robot/robot_setup.h): no option is named here. Each argument is written as the
// text its flag would get ("--key=value"; a sequence as comma-separated numbers in shortest round-trip
// digits) and converted by the CLI's OptionBinder, so values, defaults and error messages are the CLI's.
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "csfa/scan/simulated_scan.h"

namespace csfa::python {

// Keys in describeFields order: the scan's, then the robot's.
std::vector<std::string> optionKeys();

// None keeps a field's default. Throws ParameterError naming the key for a bad value, and raises
// TypeError listing the keys for an unknown one (`function` names the caller in that message).
SimulatedScanOptions scanOptions(const pybind11::dict& kwargs, const std::string& function);

// The options part of scan()'s docstring: "key (default): help" per field.
std::string scanDoc();

// csfa.Error (a ValueError) for InputError, csfa.ParameterError (a csfa.Error with .option and
// .detail) for ParameterError.
void bindErrors(pybind11::module_& m);

}  // namespace csfa::python
