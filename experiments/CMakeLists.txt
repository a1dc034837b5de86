# experiments: one program per paper figure/table; each source's header says what it reproduces and how
# to run it.
include(${PROJECT_SOURCE_DIR}/cmake/csfaWarnings.cmake)
add_executable(fig10_leaf_sweep fig10_leaf_sweep.cpp)
target_link_libraries(fig10_leaf_sweep PRIVATE csfa::csfa csfa::meshes CLI11::CLI11 TBB::tbb)
csfa_set_warnings(fig10_leaf_sweep)
add_executable(online_leaf online_leaf.cpp)
target_link_libraries(online_leaf PRIVATE csfa::csfa csfa::meshes CLI11::CLI11)
csfa_set_warnings(online_leaf)
add_executable(path_order path_order.cpp)
target_link_libraries(path_order PRIVATE csfa::csfa csfa::meshes CLI11::CLI11)
csfa_set_warnings(path_order)
