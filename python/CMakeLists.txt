include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)
# The Python module `csfa` (README, "Python"), written to build/python/ so that PYTHONPATH=build/python
# imports it from the build tree. It takes the CLI's option binding and its metrics.json and
# raster.json assembly from apps/csfa, so that both front ends accept the same options and report the
# same metrics.
pybind11_add_module(csfa_python NO_EXTRAS csfa_module.cpp scan_options.cpp
  ${PROJECT_SOURCE_DIR}/apps/csfa/option_binding.cpp ${PROJECT_SOURCE_DIR}/apps/csfa/scan_metrics.cpp
  ${PROJECT_SOURCE_DIR}/apps/csfa/raster_metrics.cpp
  ${PROJECT_SOURCE_DIR}/apps/csfa/part_size.cpp)
set_target_properties(csfa_python PROPERTIES OUTPUT_NAME csfa LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_include_directories(csfa_python PRIVATE ${PROJECT_SOURCE_DIR}/apps/csfa)
target_link_libraries(csfa_python PRIVATE csfa::csfa csfa::meshes CLI11::CLI11 nlohmann_json::nlohmann_json)
csfa_set_warnings(csfa_python)

set(CSFA_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE PATH
  "Where `cmake --install` puts the module, relative to the prefix")
install(TARGETS csfa_python LIBRARY DESTINATION ${CSFA_PYTHON_INSTALL_DIR})

# python/tests with Debian's python3-pytest; the comparisons with `csfa scan` need the CLI (CSFA_CLI).
if(CSFA_BUILD_TESTS)
  set(cli_env "")
  if(TARGET csfa_cli)
    set(cli_env CSFA_CLI=$<TARGET_FILE:csfa_cli>)
  endif()
  add_test(NAME Python.Module
    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=$<TARGET_FILE_DIR:csfa_python> ${cli_env}
      ${CSFA_PYTHON} -m pytest ${CMAKE_CURRENT_SOURCE_DIR}/tests -q -p no:cacheprovider)
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 600)
endif()
