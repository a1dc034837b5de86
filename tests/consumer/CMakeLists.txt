# A tiny downstream project: proves an installed csfa is usable with find_package(csfa).
cmake_minimum_required(VERSION 3.22)
project(csfa_consumer C CXX)
find_package(csfa REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE csfa::csfa)
