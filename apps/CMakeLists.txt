include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)
# The `csfa` command-line tool: one binary, one source file per subcommand (apps/csfa/cmd_*.cpp).
file(GLOB CSFA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/csfa/*.cpp)
add_executable(csfa_cli ${CSFA_CLI_SOURCES})
set_target_properties(csfa_cli PROPERTIES OUTPUT_NAME csfa RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(csfa_cli PRIVATE csfa::csfa csfa::meshes CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
csfa_set_warnings(csfa_cli)
install(TARGETS csfa_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
