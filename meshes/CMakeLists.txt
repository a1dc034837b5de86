include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)
# Generators of the paper's test pieces; a separate target so the library stays geometry-agnostic.
file(GLOB CSFA_MESHES_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(csfa_meshes STATIC ${CSFA_MESHES_SOURCES})
add_library(csfa::meshes ALIAS csfa_meshes)
# PIC like libcsfa, so that the Python module (a shared object) can link it.
set_target_properties(csfa_meshes PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(csfa_meshes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(csfa_meshes PUBLIC csfa::csfa)
csfa_set_warnings(csfa_meshes)
