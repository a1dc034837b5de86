include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)

# One source file per concept; areas are folders under src/.
file(GLOB_RECURSE CSFA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(csfa STATIC ${CSFA_SOURCES})
add_library(csfa::csfa ALIAS csfa)
target_compile_features(csfa PUBLIC cxx_std_20)
set_target_properties(csfa PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(csfa
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${PCL_INCLUDE_DIRS})
target_include_directories(csfa SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR} ${OMPL_INCLUDE_DIR})
target_compile_definitions(csfa PRIVATE CSFA_VERSION="${PROJECT_VERSION}" ${PCL_DEFINITIONS})
target_link_libraries(csfa
  PUBLIC Eigen3::Eigen
  PRIVATE ${PCL_LIBRARIES} CGAL::CGAL embree assimp::assimp TBB::tbb nlohmann_json::nlohmann_json
          TKernel TKMath TKG2d TKG3d TKGeomBase fcl ${OMPL_LIBRARIES})
csfa_set_warnings(csfa)

include(CMakePackageConfigHelpers)
install(TARGETS csfa EXPORT csfaTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT csfaTargets NAMESPACE csfa:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/csfa)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/csfaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/csfaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/csfa)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/csfaConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/csfaConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/csfaConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/csfa)
