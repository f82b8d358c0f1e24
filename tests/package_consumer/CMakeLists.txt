# A downstream project: finds the installed lidarwx package and links its targets.
cmake_minimum_required(VERSION 3.22)
project(lidarwx_consumer LANGUAGES C CXX)
find_package(lidarwx 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE lidarwx::device lidarwx::firmware_shim)
