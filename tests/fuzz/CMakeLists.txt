# libFuzzer targets (CSFA_BUILD_FUZZERS=ON, clang only; scripts/fuzz.sh TARGET SECONDS builds and runs
# one): the mesh loader once per format (fuzz_mesh_stl, _obj, _ply, _off) and the point-cloud reader
# (fuzz_point_cloud), the readings log of `csfa replay` (fuzz_readings) and the answer parser of
# `csfa serve` (fuzz_serve_message). Seed inputs are in corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CSFA_BUILD_FUZZERS needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(scripts/fuzz.sh does)")
endif()

set(CSFA_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

# Only the parsing code, compiled from the library's own sources with coverage instrumentation
# (fuzzer-no-link); the rest of csfa (CGAL, PCL, Embree) is never reached from a file parser.
set(CSFA_SRC ${PROJECT_SOURCE_DIR}/libcsfa/src)
add_library(csfa_fuzz_parsers STATIC
  ${CSFA_SRC}/io/scan_files.cpp
  ${CSFA_SRC}/planner/planner.cpp
  ${CSFA_SRC}/io/internal/ply_header.cpp
  ${CSFA_SRC}/mesh/load.cpp
  ${CSFA_SRC}/mesh/triangle_mesh.cpp
  ${CSFA_SRC}/mesh/internal/assimp_import.cpp
  ${CSFA_SRC}/mesh/internal/file_checks.cpp
  ${CSFA_SRC}/io/readings_csv.cpp
  ${CSFA_SRC}/io/parse.cpp
  ${CSFA_SRC}/scan/serve_session.cpp)
target_compile_features(csfa_fuzz_parsers PUBLIC cxx_std_20)
target_include_directories(csfa_fuzz_parsers
  PUBLIC ${PROJECT_SOURCE_DIR}/libcsfa/include
  PRIVATE ${CSFA_SRC})
target_link_libraries(csfa_fuzz_parsers PUBLIC Eigen3::Eigen PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
target_compile_options(csfa_fuzz_parsers PRIVATE -fsanitize=fuzzer-no-link ${CSFA_FUZZ_SANITIZERS})
csfa_set_warnings(csfa_fuzz_parsers)

function(csfa_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE csfa_fuzz_parsers)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${CSFA_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${CSFA_FUZZ_SANITIZERS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  csfa_set_warnings(${name})
endfunction()

foreach(format stl obj ply off)
  csfa_add_fuzzer(fuzz_mesh_${format} fuzz_mesh_load.cpp)
  target_compile_definitions(fuzz_mesh_${format} PRIVATE CSFA_FUZZ_EXTENSION=".${format}")
endforeach()
csfa_add_fuzzer(fuzz_point_cloud fuzz_point_cloud.cpp)
csfa_add_fuzzer(fuzz_serve_message fuzz_serve_message.cpp)
csfa_add_fuzzer(fuzz_readings fuzz_readings.cpp)
