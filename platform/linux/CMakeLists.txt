# Host platform layer (Linux): may use the standard library and system libraries.
find_package(PkgConfig QUIET)
find_path(PCAP_INCLUDE_DIR pcap/pcap.h REQUIRED)
find_library(PCAP_LIBRARY pcap REQUIRED)

add_library(lidarwx_linux STATIC src/capture_reader.cpp src/sensor_probe.cpp)
add_library(lidarwx::linux ALIAS lidarwx_linux)
target_include_directories(lidarwx_linux PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(lidarwx_linux PRIVATE ${PCAP_INCLUDE_DIR})
target_link_libraries(lidarwx_linux PUBLIC lidarwx_device PRIVATE ${PCAP_LIBRARY})
set_target_properties(lidarwx_linux PROPERTIES EXPORT_NAME linux)
lidarwx_host_flags(lidarwx_linux)

# Real-time I/O for the cyclic task: UDP packet source, SocketCAN and candump-log sinks,
# cyclic executive. Only libc: the static VM test programs link it without libpcap.
add_library(lidarwx_linux_io STATIC
  src/udp_packet_source.cpp
  src/socketcan_sink.cpp
  src/candump_log_sink.cpp
  src/cyclic_executive.cpp
  src/model_file.cpp
  src/read_file.cpp)
add_library(lidarwx::linux_io ALIAS lidarwx_linux_io)
target_include_directories(lidarwx_linux_io PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidarwx_linux_io PUBLIC lidarwx_device)
set_target_properties(lidarwx_linux_io PROPERTIES EXPORT_NAME linux_io)
lidarwx_host_flags(lidarwx_linux_io)
