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
