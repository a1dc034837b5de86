cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's VTK (pulled in by some PCL components) needs MPI::MPI_C.
project(csfa VERSION 0.1.0 LANGUAGES C CXX)

option(CSFA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CSFA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CSFA_BUILD_EXPERIMENTS "Build the paper's experiment programs" ON)
option(CSFA_BUILD_APPS "Build the csfa command-line tool" ON)
option(CSFA_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang only; see scripts/fuzz.sh)" OFF)

# Debian's python3 (PYTHON= overrides it) runs the script tests and is the one the module is built for.
if(DEFINED ENV{PYTHON})
  set(CSFA_PYTHON_DEFAULT $ENV{PYTHON})
else()
  set(CSFA_PYTHON_DEFAULT /usr/bin/python3)
endif()
set(CSFA_PYTHON ${CSFA_PYTHON_DEFAULT} CACHE FILEPATH "Python 3 that runs the script tests and imports the module")
set(Python_EXECUTABLE ${CSFA_PYTHON} CACHE FILEPATH "Python the csfa module is built for")
find_package(Python 3 COMPONENTS Interpreter Development)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
option(CSFA_BUILD_PYTHON "Build the Python module csfa (needs pybind11 and Python's headers)" ${pybind11_FOUND})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)

# Eigen must be found in config mode before PCL so that Eigen3::Eigen exists.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PCL 1.12 REQUIRED COMPONENTS common octree kdtree search)
find_package(CGAL REQUIRED)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# OpenCASCADE: the B-spline basis and surfaces of the spline-surface baseline planner (private).
find_package(OpenCASCADE REQUIRED COMPONENTS FoundationClasses ModelingData)
# FCL: the UR10e's collision model (robot/collision_model.h, private).
find_package(fcl REQUIRED)
# OMPL: RRT-Connect transits of --avoid-collisions (robot/transit_planner.h, private).
find_package(ompl REQUIRED)

add_subdirectory(libcsfa)
add_subdirectory(meshes)
if(CSFA_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(CSFA_BUILD_EXPERIMENTS)
  add_subdirectory(experiments)
endif()
if(CSFA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CSFA_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
# After enable_testing(), which python/ needs for its test.
if(CSFA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(CSFA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
