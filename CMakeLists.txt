cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's VTK (pulled in by some PCL components) needs MPI::MPI_C.
project(csfa VERSION 0.1.0 LANGUAGES C CXX)

option(CSFA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CSFA_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CSFA_BUILD_EXPERIMENTS "Build the paper's experiment programs" ON)
option(CSFA_BUILD_APPS "Build the csfa command-line tool" ON)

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
if(CSFA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
