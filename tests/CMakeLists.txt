include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)
find_package(GTest REQUIRED)
include(GoogleTest)
# tests/<area>/<concept>_test.cpp mirror libcsfa/; one binary per area keeps relinks small.
file(GLOB CSFA_TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area IN LISTS CSFA_TEST_AREAS)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area} AND NOT area STREQUAL "support")
    file(GLOB area_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp)
    if(area_sources)
      add_executable(test_${area} ${area_sources})
      target_link_libraries(test_${area} PRIVATE csfa::csfa csfa::meshes GTest::gtest GTest::gtest_main GTest::gmock)
      target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(test_${area} PRIVATE CSFA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      if(TARGET csfa_cli)
        # CLI tests run the real binary.
        target_compile_definitions(test_${area} PRIVATE CSFA_CLI_PATH="$<TARGET_FILE:csfa_cli>")
        add_dependencies(test_${area} csfa_cli)
      endif()
      csfa_set_warnings(test_${area})
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()
# The spline planner's tests reach its private B-spline fit (libcsfa/src/planner/internal).
if(TARGET test_planner)
  target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/libcsfa/src)
endif()
# The sensor tests compare the noise stream made ahead (libcsfa/src/sensor/internal) with one draw at a time.
if(TARGET test_sensor)
  target_include_directories(test_sensor PRIVATE ${PROJECT_SOURCE_DIR}/libcsfa/src)
endif()
# The memory tests compare the hash's fast key arithmetic with PCL's (libcsfa/src/memory/internal).
if(TARGET test_memory)
  target_include_directories(test_memory PRIVATE ${PROJECT_SOURCE_DIR}/libcsfa/src)
endif()
# The robot tests check the UR10e kinematics against orocos-KDL (Debian liborocos-kdl-dev).
if(TARGET test_robot)
  find_package(orocos_kdl REQUIRED)
  target_link_libraries(test_robot PRIVATE ${orocos_kdl_LIBRARIES})
  target_include_directories(test_robot SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
endif()

# find_package(csfa) from an installed tree (STYLE.md 10): install into the build folder, then build
# and run tests/consumer against it. Not in a sanitized build: the consumer links without the runtime.
if(NOT CSFA_SANITIZE)
  add_test(NAME InstalledPackage.ConsumerBuildsAndRuns
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
  set_tests_properties(InstalledPackage.ConsumerBuildsAndRuns PROPERTIES TIMEOUT 600)
endif()

# Python-driven tests run on CSFA_PYTHON (top-level CMakeLists.txt), standard library only.
# csfa-bench-report's arguments: --help shows the usage, anything unknown is one line and exit 2 at once.
if(CSFA_BUILD_BENCH)
  add_test(NAME BenchReport.UnknownArgumentsAreOneLineAndExit2
    COMMAND ${CSFA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench/report_arguments_test.py
      $<TARGET_FILE:csfa_bench_report>)
  set_tests_properties(BenchReport.UnknownArgumentsAreOneLineAndExit2 PROPERTIES TIMEOUT 120)
endif()
# The experiments' --pieces check (experiments/known_pieces.h): an unknown piece is one line and exit 2.
set(csfa_piece_experiments)
foreach(experiment path_order creases csfa_vs_spline sensor_study robot_study reach_study)
  if(TARGET ${experiment})
    list(APPEND csfa_piece_experiments $<TARGET_FILE:${experiment}>)
  endif()
endforeach()
if(csfa_piece_experiments)
  add_test(NAME Experiments.RejectAnUnknownPiece
    COMMAND ${CSFA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/experiments/unknown_piece_test.py
      --work ${CMAKE_CURRENT_BINARY_DIR}/unknown_piece ${csfa_piece_experiments})
  set_tests_properties(Experiments.RejectAnUnknownPiece PROPERTIES TIMEOUT 300)
endif()
# `csfa serve` against the shipped Python client (scripts/serve_client.py), over a pipe and over
# loopback TCP; replay and serve byte-identical to the simulator; protocol errors.
if(TARGET csfa_cli)
  foreach(case pipe tcp identical protocol)
    add_test(NAME Serve.PythonClient.${case}
      COMMAND ${CSFA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/serve/serve_test.py $<TARGET_FILE:csfa_cli> ${case})
    set_tests_properties(Serve.PythonClient.${case} PROPERTIES TIMEOUT 300)
  endforeach()
endif()
# `csfa view` in a real browser: headless Chromium renders a flat-plate page and the screenshot is checked
# (tests/cli/view_browser_test.py). Skipped (exit 77) where Chromium is not installed; scripts/ci_view.sh
# installs it and requires the test to run.
if(TARGET csfa_cli)
  add_test(NAME CliView.RendersInHeadlessChromium
    COMMAND ${CSFA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/view_browser_test.py
      --csfa $<TARGET_FILE:csfa_cli> --work ${CMAKE_CURRENT_BINARY_DIR}/view_browser)
  set_tests_properties(CliView.RendersInHeadlessChromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS browser)
endif()
# scripts/figure3d.py renders a flat-plate scan in the paper's colours, deterministically; skipped (exit 77)
# without python3-vtk9 and xvfb.
if(TARGET csfa_cli)
  add_test(NAME Figure3d.RendersPlateInPaperColours
    COMMAND ${CSFA_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/figure3d_test.py
      --csfa $<TARGET_FILE:csfa_cli> --work ${CMAKE_CURRENT_BINARY_DIR}/figure3d)
  set_tests_properties(Figure3d.RendersPlateInPaperColours PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
