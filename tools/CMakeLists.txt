# Host code, by kind: libraries (host/), applications (apps/); scripts/ and data/ hold no
# targets. The applications' executables stay in this directory's build folder
# (build/<preset>/tools/lidarwx, .../lidarwxd), the path the README, docs and scripts cite.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_subdirectory(host/toml_guard)
add_subdirectory(host/sim)
add_subdirectory(host/train)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_subdirectory(apps/lidarwx)
add_subdirectory(apps/lidarwxd)
