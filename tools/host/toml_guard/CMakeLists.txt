# Refuses TOML text that would reach undefined behaviour in Debian's toml++ (toml_guard.hpp).
add_library(lidarwx_toml_guard STATIC toml_guard.cpp)
target_include_directories(lidarwx_toml_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
lidarwx_host_flags(lidarwx_toml_guard)
