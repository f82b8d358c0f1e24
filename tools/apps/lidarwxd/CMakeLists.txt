# The daemon (docs/daemon.md): libc and the device library only, no libpcap. Its
# configuration loader is a library of its own: the daemon and the fuzz target link it.
add_library(lidarwxd_config STATIC config.cpp)
target_include_directories(lidarwxd_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lidarwxd_config PUBLIC lidarwx_device PRIVATE lidarwx_toml_guard lidarwx_linux_io)
lidarwx_host_flags(lidarwxd_config)

add_executable(lidarwxd main.cpp)
target_include_directories(lidarwxd PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(lidarwxd PRIVATE lidarwxd_config lidarwx_linux_io lidarwx_device)
lidarwx_host_flags(lidarwxd)
install(TARGETS lidarwxd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The same, statically linked, for the QEMU VM test (tests/vm, vm_daemon_vcan). Not in
# sanitized builds (fuzz, asan): AddressSanitizer cannot link statically.
if(LIDARWX_STATIC_OK)
  add_executable(lidarwxd_static main.cpp)
  target_include_directories(lidarwxd_static PRIVATE ${CLI11_INCLUDE_DIR})
  target_link_libraries(lidarwxd_static PRIVATE lidarwxd_config lidarwx_linux_io lidarwx_device)
  target_link_options(lidarwxd_static PRIVATE -static)
  lidarwx_host_flags(lidarwxd_static)
endif()
