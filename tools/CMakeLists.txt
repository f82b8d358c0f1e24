# Host command-line tools.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_subdirectory(simulator)

add_executable(lidarwx
  lidarwx/main.cpp
  lidarwx/pipeline_options.cpp
  lidarwx/recording_run.cpp
  lidarwx/cmd_decode.cpp
  lidarwx/cmd_features.cpp
  lidarwx/cmd_simulate.cpp
  lidarwx/cmd_dataset.cpp)
target_include_directories(lidarwx PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/lidarwx)
target_link_libraries(lidarwx PRIVATE lidarwx_sim lidarwx_linux lidarwx_device)
lidarwx_host_flags(lidarwx)
install(TARGETS lidarwx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
