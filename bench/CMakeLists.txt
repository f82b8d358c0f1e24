# Performance measurements (docs/performance.md). Host only: added by the top-level
# CMakeLists.txt when LIDARWX_BUILD_BENCHMARKS is on and the build is not cross compiling.
#
#   lidarwx_bench_pipeline     Google Benchmark: ns per packet and the ratio to a byte-read floor
#   lidarwx_callgrind_packets  N packets of one case, for tools/scripts/callgrind-per-packet.sh
#
# Meaningful numbers need -DCMAKE_BUILD_TYPE=Release (both targets warn otherwise).

find_package(benchmark REQUIRED)

if(NOT CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
  message(STATUS "lidarwx benchmarks: CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}', "
                 "use Release for numbers worth recording")
endif()

# Packet sets shared by both executables. The synthetic streams come from the tests'
# packet builder, compiled here by path (it needs only the device library).
add_library(lidarwx_bench_cases STATIC
  bench_cases.cpp
  ${PROJECT_SOURCE_DIR}/tests/device/support/packet_builder.cpp)
target_include_directories(lidarwx_bench_cases PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/tests/device)
target_link_libraries(lidarwx_bench_cases PUBLIC lidarwx_device)
target_compile_definitions(lidarwx_bench_cases PRIVATE
  LIDARWX_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
lidarwx_host_flags(lidarwx_bench_cases)

add_executable(lidarwx_bench_pipeline bench_pipeline.cpp)
target_link_libraries(lidarwx_bench_pipeline PRIVATE lidarwx_bench_cases lidarwx_firmware_shim
                      benchmark::benchmark)
lidarwx_host_flags(lidarwx_bench_pipeline)

# Uses valgrind/callgrind.h client requests when the header is installed (Debian: valgrind).
add_executable(lidarwx_callgrind_packets callgrind_packets.cpp)
target_link_libraries(lidarwx_callgrind_packets PRIVATE lidarwx_bench_cases)
lidarwx_host_flags(lidarwx_callgrind_packets)

# Simulation speed in multiples of real time (docs/simulation.md, "Cost").
add_executable(lidarwx_bench_simulation bench_simulation.cpp)
target_link_libraries(lidarwx_bench_simulation PRIVATE lidarwx_sim)
target_compile_definitions(lidarwx_bench_simulation PRIVATE LIDARWX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
lidarwx_host_flags(lidarwx_bench_simulation)

# Per-firing cost of the weather model.
add_executable(lidarwx_bench_weather bench_weather.cpp)
target_link_libraries(lidarwx_bench_weather PRIVATE lidarwx_sim)
lidarwx_host_flags(lidarwx_bench_weather)

# The daemon's cycle: CyclicTask::step() duration and packet-to-CAN latency at frame end
# (plain program, prints p50/p99/max). CPU use of the real daemon:
# tools/scripts/bench-daemon.sh.
add_executable(lidarwx_bench_cyclic_task bench_cyclic_task.cpp)
target_link_libraries(lidarwx_bench_cyclic_task PRIVATE lidarwx_bench_cases)
lidarwx_host_flags(lidarwx_bench_cyclic_task)
