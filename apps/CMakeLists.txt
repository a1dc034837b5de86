include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)
# The `csfa` command-line tool: one binary, one source file per subcommand (apps/csfa/cmd_*.cpp).
file(GLOB CSFA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/csfa/*.cpp)
add_executable(csfa_cli ${CSFA_CLI_SOURCES})
set_target_properties(csfa_cli PROPERTIES OUTPUT_NAME csfa RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(csfa_cli PRIVATE csfa::csfa csfa::meshes CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
csfa_set_warnings(csfa_cli)
install(TARGETS csfa_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# `csfa view` writes self-contained HTML: the page template, its script and the vendored three.js
# bundle (apps/csfa/viewer/vendor, refreshed by scripts/update_three.sh) are compiled into the binary,
# so neither the build nor the page needs npm or a network.
set(CSFA_VIEWER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/csfa/viewer)
set(CSFA_VIEWER_INPUTS ${CSFA_VIEWER_DIR}/vendor/three.min.js ${CSFA_VIEWER_DIR}/viewer.js ${CSFA_VIEWER_DIR}/viewer.html)
set(CSFA_VIEWER_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/generated/viewer_assets.cpp)
add_custom_command(OUTPUT ${CSFA_VIEWER_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CSFA_VIEWER_ASSETS} -DHEADER=viewer/assets.h -DNAMESPACE=csfa::cli::viewer
    "-DASSETS=threeJs=${CSFA_VIEWER_DIR}/vendor/three.min.js|viewerJs=${CSFA_VIEWER_DIR}/viewer.js|viewerHtml=${CSFA_VIEWER_DIR}/viewer.html"
    -P ${PROJECT_SOURCE_DIR}/cmake/csfaEmbedText.cmake
  DEPENDS ${CSFA_VIEWER_INPUTS} ${PROJECT_SOURCE_DIR}/cmake/csfaEmbedText.cmake
  COMMENT "Embedding the csfa view page and three.js"
  VERBATIM)
target_sources(csfa_cli PRIVATE ${CSFA_VIEWER_ASSETS})
target_include_directories(csfa_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/csfa)
