# A downstream project: uses the installed tubewalk package only.
cmake_minimum_required(VERSION 3.22)
project(tubewalk_consumer LANGUAGES CXX)
find_package(tubewalk 0.1 REQUIRED)
add_executable(tubewalk_consumer main.cpp)
target_link_libraries(tubewalk_consumer PRIVATE tubewalk::graph tubewalk::core)
