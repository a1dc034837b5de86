include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)
# Benchmarks. csfa-bench-report prints the JSON that `csfa bench --json` shows; csfa_microbench is the
# Google Benchmark view of the same workloads (bench/workloads.h).
add_executable(csfa_bench_report report.cpp)
set_target_properties(csfa_bench_report PROPERTIES OUTPUT_NAME csfa-bench-report
                                                   RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
# The order section switches the shortest order's search (libcsfa/src/planner/internal/open_list.h).
target_include_directories(csfa_bench_report PRIVATE ${PCL_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/libcsfa/src)
target_compile_definitions(csfa_bench_report PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(csfa_bench_report PRIVATE csfa::csfa csfa::meshes ${PCL_LIBRARIES} TBB::tbb
                                                nlohmann_json::nlohmann_json)
csfa_set_warnings(csfa_bench_report)

add_executable(csfa_microbench micro.cpp)
set_target_properties(csfa_microbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(csfa_microbench PRIVATE csfa::csfa csfa::meshes benchmark::benchmark)
csfa_set_warnings(csfa_microbench)

# The spline baseline's refit by factor updates against a full factorisation per refit (the private fit).
add_executable(csfa_spline_bench spline_refit.cpp)
set_target_properties(csfa_spline_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_include_directories(csfa_spline_bench PRIVATE ${PROJECT_SOURCE_DIR}/libcsfa/src)
target_link_libraries(csfa_spline_bench PRIVATE csfa::csfa benchmark::benchmark)
csfa_set_warnings(csfa_spline_bench)

# The true-collision check: the culled advancement against the reference path (robot/collision_model.h).
add_executable(csfa_collision_bench collision.cpp)
set_target_properties(csfa_collision_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(csfa_collision_bench PRIVATE csfa::csfa csfa::meshes benchmark::benchmark)
csfa_set_warnings(csfa_collision_bench)
