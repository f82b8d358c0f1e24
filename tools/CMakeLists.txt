# Host command-line tools.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
# Refuses TOML text that would reach undefined behaviour in Debian's toml++ (toml_guard.hpp).
add_library(lidarwx_toml_guard STATIC toml_guard/toml_guard.cpp)
target_include_directories(lidarwx_toml_guard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/toml_guard)
lidarwx_host_flags(lidarwx_toml_guard)
add_subdirectory(simulator)
add_subdirectory(trainer)

add_executable(lidarwx
  lidarwx/main.cpp
  lidarwx/pipeline_options.cpp
  lidarwx/recording_run.cpp
  lidarwx/cmd_decode.cpp
  lidarwx/cmd_features.cpp
  lidarwx/cmd_simulate.cpp
  lidarwx/cmd_dataset.cpp
  lidarwx/cmd_classify.cpp
  lidarwx/cmd_model_header.cpp
  lidarwx/default_models.cpp
  lidarwx/cmd_replay.cpp
  lidarwx/cmd_convert.cpp)
target_include_directories(lidarwx PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/lidarwx)
target_link_libraries(lidarwx PRIVATE lidarwx_sim lidarwx_linux lidarwx_linux_io lidarwx_device)
if(TARGET lidarwx_train)
  target_sources(lidarwx PRIVATE lidarwx/cmd_train.cpp lidarwx/cmd_eval.cpp
                                 lidarwx/coverage_table.cpp)
  target_link_libraries(lidarwx PRIVATE lidarwx_train)
  target_compile_definitions(lidarwx PRIVATE LIDARWX_HAVE_TRAINER=1)
endif()
lidarwx_host_flags(lidarwx)
install(TARGETS lidarwx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The daemon (docs/daemon.md): libc and the device library only, no libpcap. Its
# configuration loader is a library of its own: the daemon and the fuzz target link it.
add_library(lidarwxd_config STATIC lidarwxd/config.cpp)
target_include_directories(lidarwxd_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/lidarwxd)
target_link_libraries(lidarwxd_config PUBLIC lidarwx_device PRIVATE lidarwx_toml_guard lidarwx_linux_io)
lidarwx_host_flags(lidarwxd_config)

add_executable(lidarwxd lidarwxd/main.cpp)
target_include_directories(lidarwxd PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(lidarwxd PRIVATE lidarwxd_config lidarwx_linux_io lidarwx_device)
lidarwx_host_flags(lidarwxd)
install(TARGETS lidarwxd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The same, statically linked, for the QEMU VM test (tests/vm, vm_daemon_vcan). Not in
# sanitized builds (fuzz, asan): AddressSanitizer cannot link statically.
if(LIDARWX_STATIC_OK)
  add_executable(lidarwxd_static lidarwxd/main.cpp)
  target_include_directories(lidarwxd_static PRIVATE ${CLI11_INCLUDE_DIR})
  target_link_libraries(lidarwxd_static PRIVATE lidarwxd_config lidarwx_linux_io lidarwx_device)
  target_link_options(lidarwxd_static PRIVATE -static)
  lidarwx_host_flags(lidarwxd_static)
endif()
