# Unit, golden and property tests (GoogleTest). Device tests (device/) exercise the device
# library directly; those that read recordings add the host platform layer (libpcap). Host
# platform tests are in platform/, the host libraries' tests in tools/host/*/tests.

if(LIDARWX_USE_SYSTEM_GTEST)
  find_package(GTest REQUIRED)
else()
  # Cross builds: build GoogleTest from Debian's sources for the target.
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  if(NOT TARGET GTest::gtest)  # Debian's source tree defines these aliases itself
    add_library(GTest::gtest ALIAS gtest)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
endif()
find_path(EIGEN3_INCLUDE_DIR Eigen/Dense PATH_SUFFIXES eigen3 REQUIRED)

set(LIDARWX_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# Device test support (device/support/): packet builders, the double-precision references,
# the cyclic task's fakes, packets through a pipeline. The device library, GoogleTest and
# Eigen's headers only: no libpcap, no simulator.
add_library(lidarwx_device_test_support STATIC
  device/support/cyclic_fakes.cpp
  device/support/packet_builder.cpp
  device/support/pipeline_runner.cpp
  device/support/reference_decoder.cpp
  device/support/reference_features.cpp)
target_include_directories(lidarwx_device_test_support PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/device ${EIGEN3_INCLUDE_DIR})
target_link_libraries(lidarwx_device_test_support PUBLIC lidarwx_device GTest::gtest)
target_compile_definitions(lidarwx_device_test_support PUBLIC
  LIDARWX_TEST_DATA_DIR="${LIDARWX_TEST_DATA_DIR}")

# Host test support: recordings (pcap or raw payload files) read by the host platform layer
# and run through a pipeline (run_recording in support/pipeline_runner.hpp). Links libpcap.
add_library(lidarwx_host_test_support STATIC platform/recording_runner.cpp)
target_link_libraries(lidarwx_host_test_support PUBLIC lidarwx_device_test_support lidarwx_linux)

include(GoogleTest)
# lidarwx_test(name [HOST] sources...): a GoogleTest program on the device test support;
# HOST adds the host test support (recordings, libpcap).
function(lidarwx_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "HOST" "" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE lidarwx_device_test_support GTest::gtest_main)
  if(arg_HOST)
    target_link_libraries(${name} PRIVATE lidarwx_host_test_support)
  endif()
  lidarwx_host_flags(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

# ---- device tests (device/): the device library alone, no libpcap ------------------------
lidarwx_test(lidarwx_unit_tests
  device/test_trig_table.cpp
  device/test_fixed_point.cpp
  device/test_point_buffer.cpp
  device/test_packet_check.cpp
  device/test_decoder.cpp
  device/test_encoder.cpp
  device/test_frame_assembly.cpp
  device/test_timeline_resync.cpp
  device/test_time_resolution.cpp
  device/test_isolated_returns.cpp
  device/test_revolution_returns.cpp
  device/test_accumulator_bounds.cpp
  device/test_roi_return_test.cpp
  device/test_pipeline_config.cpp
  device/test_weather_model.cpp
  device/test_novelty_detector.cpp
  device/test_compiled_model.cpp)

target_link_libraries(lidarwx_unit_tests PRIVATE lidarwx_firmware_shim)  # the C API's window

# CAN output: E2E protection, weather status tracking, frames, the C task API.
lidarwx_test(lidarwx_can_tests
  device/test_e2e_profile1.cpp
  device/test_weather_status.cpp
  device/test_can_messages.cpp
  device/test_c_task_api.cpp)
# The C task API's tests see the shim's model handle (firmware_shim/c_shim_internal.hpp).
target_link_libraries(lidarwx_can_tests PRIVATE lidarwx_firmware_shim)
target_include_directories(lidarwx_can_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware_shim)

# The whole task from a C99 program, linked as C firmware links it (C API, shipped model).
enable_language(C)
add_executable(c_task_from_c device/c_task_from_c.c)
set_target_properties(c_task_from_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
target_compile_options(c_task_from_c PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(c_task_from_c PRIVATE lidarwx_firmware_shim)
add_test(NAME c_task_from_c COMMAND c_task_from_c)

# Counts heap allocations by replacing operator new and malloc: not in sanitized builds,
# where AddressSanitizer owns malloc (the plain dev build runs it).
if(NOT LIDARWX_SANITIZE)
  lidarwx_test(lidarwx_allocation_tests device/test_no_allocation.cpp)
endif()

# ---- device code on recordings: the device tests that read tests/data, and the reader ----
lidarwx_test(lidarwx_recording_tests HOST
  platform/test_capture_reader.cpp
  device/test_features.cpp
  device/test_sensor_detection.cpp
  device/test_golden_recordings.cpp
  device/test_reference_agreement.cpp
  device/test_cyclic_task.cpp)

# ---- host libraries' tests, kept with their library (tools/host/*/tests) ------------------
add_subdirectory(${PROJECT_SOURCE_DIR}/tools/host/sim/tests
                 ${PROJECT_BINARY_DIR}/tools/host/sim/tests)
if(TARGET lidarwx_train)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/host/train/tests
                   ${PROJECT_BINARY_DIR}/tools/host/train/tests)
endif()

# Host platform I/O: UDP source, CAN sinks, cyclic executive (loopback sockets, no CAN).
# Host only: under qemu-user these would test its syscall translation (recvmmsg control
# messages, timerfd, signalfd) more than this code.
if(NOT CMAKE_CROSSCOMPILING)
  lidarwx_test(lidarwx_platform_tests
    platform/test_udp_packet_source.cpp
    platform/test_can_sinks.cpp
    platform/test_cyclic_executive.cpp)
  target_include_directories(lidarwx_platform_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(lidarwx_platform_tests PRIVATE lidarwx_linux_io)

  # The candump log as its real readers see it: python-can and can-utils' log2asc.
  add_executable(write_candump_log platform/write_candump_log.cpp)
  target_link_libraries(write_candump_log PRIVATE lidarwx_linux_io)
  lidarwx_host_flags(write_candump_log)
  add_test(NAME candump_log_readers
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/platform/check_candump_log.py
            $<TARGET_FILE:write_candump_log>)
endif()

# SocketCAN for real: static programs inside a QEMU VM with vcan0
# (tools/scripts/vm/run-vcan-test.sh).
# Skipped (exit 77) when qemu-system-x86_64 is missing, unless LIDARWX_VM_REQUIRE=1 (CI).
# Not in sanitized builds: the programs are static, which AddressSanitizer cannot link.
if(LIDARWX_STATIC_OK AND NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  find_package(Threads REQUIRED)
  add_executable(socketcan_sink_check vm/socketcan_sink_check.cpp)
  target_link_libraries(socketcan_sink_check PRIVATE lidarwx_linux_io)  # libc only, no libpcap
  target_link_options(socketcan_sink_check PRIVATE -static)
  lidarwx_host_flags(socketcan_sink_check)
  # Latency of the platform path (not a test: numbers for docs/platform-linux.md).
  add_executable(io_latency platform/io_latency.cpp)
  target_include_directories(io_latency PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(io_latency PRIVATE lidarwx_linux_io Threads::Threads)
  target_link_options(io_latency PRIVATE -static)
  lidarwx_host_flags(io_latency)
  set(vm_script ${PROJECT_SOURCE_DIR}/tools/scripts/vm/run-vcan-test.sh)
  add_test(NAME vm_socketcan_sink
    COMMAND ${vm_script} --module kernel/net/sched/sch_plug.ko
            $<TARGET_FILE:socketcan_sink_check> -- socketcan_sink_check)
  # The harness itself must report a failing command as FAIL, exit 1.
  add_test(NAME vm_harness_reports_failure
    COMMAND bash -c "out=$(\"$0\" -- sh -c 'echo inside; exit 3'); rc=$?; echo \"$out\"; \
      [ $rc -eq 77 ] && exit 77; [ $rc -eq 1 ] && grep -qx 'LIDARWX-VM-RESULT: FAIL (exit 3)' <<<\"$out\"" ${vm_script})
  set_tests_properties(vm_socketcan_sink vm_harness_reports_failure PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK qemu_vm)
endif()

# Every public header compiles on its own.
file(GLOB LIDARWX_PUBLIC_HEADERS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/lidarwx/*.hpp)
set(header_sources "")
foreach(header IN LISTS LIDARWX_PUBLIC_HEADERS)
  string(MAKE_C_IDENTIFIER ${header} id)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
  file(WRITE ${src}.in "#include \"${header}\"\n#include \"${header}\"\n")
  configure_file(${src}.in ${src} COPYONLY)
  list(APPEND header_sources ${src})
endforeach()
add_library(lidarwx_header_check OBJECT ${header_sources})
target_link_libraries(lidarwx_header_check PRIVATE lidarwx_device)
lidarwx_device_flags(lidarwx_header_check)

# The device-code checker must reject what it is meant to reject. A plain interpreter path,
# not the imported target: ctest would run a target through the cross emulator.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME device_code_check_rejects_heap_and_exceptions
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/check_device_code.py
          ${CMAKE_CURRENT_SOURCE_DIR}/checker_fixtures bad)
# The fixture holds five violations; matching the count (not just a failure) makes sure the
# checker failed for the right reason.
set_tests_properties(device_code_check_rejects_heap_and_exceptions PROPERTIES
  PASS_REGULAR_EXPRESSION "device code check: 5 violation")
add_test(NAME device_code_check_accepts_clean_code
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/check_device_code.py
          ${CMAKE_CURRENT_SOURCE_DIR}/checker_fixtures good)
add_test(NAME device_code_check_on_the_real_tree
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/cmake/check_device_code.py
          ${PROJECT_SOURCE_DIR})

# tools/scripts/stack_bound.py (the Cortex-M7 worst-case stack, run by cross-check.sh) on
# hand-written call graphs: it sums the deepest chain with the allowance for externals,
# and fails on a chain over the limit, on recursion and on a dynamic frame.
set(stack_bound ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/scripts/stack_bound.py)
set(stack_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/stack_bound_fixtures)
add_test(NAME stack_bound_sums_the_deepest_chain
  COMMAND ${stack_bound} ${stack_fixtures}/bounded --root lidarwx_task_step
          --external-bytes 32 --limit 172)
set_tests_properties(stack_bound_sums_the_deepest_chain PROPERTIES
  PASS_REGULAR_EXPRESSION "lidarwx_task_step: worst-case stack 172 bytes")
add_test(NAME stack_bound_fails_over_the_limit
  COMMAND ${stack_bound} ${stack_fixtures}/bounded --root lidarwx_task_step
          --external-bytes 32 --limit 171)
set_tests_properties(stack_bound_fails_over_the_limit PROPERTIES WILL_FAIL TRUE)
add_test(NAME stack_bound_rejects_recursion_and_dynamic_frames
  COMMAND ${stack_bound} ${stack_fixtures}/unbounded --root lidarwx_task_step
          --root lidarwx_task_feed)
set_tests_properties(stack_bound_rejects_recursion_and_dynamic_frames PROPERTIES
  PASS_REGULAR_EXPRESSION "UNBOUNDED: recursion.*UNBOUNDED: dynamic frame")

# Static analysis of the device code with the build's own flags (compile_commands.json):
# cppcheck here; clang-tidy (.clang-tidy: bugprone, cert, performance) runs in the build
# itself (LIDARWX_CLANG_TIDY, top-level CMakeLists.txt). Any finding fails. The fixture holds
# one finding for each tool: the runner must report it, so the checks are proven to catch
# (the message comes only with a failing exit). Host builds only (a cross build's flags are
# not the host compiler's), and not again in sanitized builds.
if(NOT CMAKE_CROSSCOMPILING AND NOT LIDARWX_SANITIZE)
  set(static_analysis ${PROJECT_SOURCE_DIR}/cmake/run_static_analysis.py)
  add_test(NAME static_cppcheck
    COMMAND ${Python3_EXECUTABLE} ${static_analysis} cppcheck ${PROJECT_BINARY_DIR}
            ${PROJECT_SOURCE_DIR})
  foreach(tool clang-tidy cppcheck)
    string(REPLACE "-" "_" id ${tool})
    add_test(NAME static_${id}_reports_findings
      COMMAND ${Python3_EXECUTABLE} ${static_analysis} ${tool} ${PROJECT_BINARY_DIR}
              ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_SOURCE_DIR}/static_analysis_fixture/findings.cpp)
    set_tests_properties(static_${id}_reports_findings PROPERTIES
      PASS_REGULAR_EXPRESSION "${tool}: 1 finding")
  endforeach()
endif()

if(NOT CMAKE_CROSSCOMPILING)
  # find_package(lidarwx) works for a downstream project after cmake --install.
  add_test(NAME package_install_and_consume
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
            -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package_consumer
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_consumer
            "-DCONSUMER_FLAGS=${LIDARWX_SANITIZER_FLAGS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer/run.cmake)
  # The CAN contract: frames packed by the library decode with docs/lidarwx.dbc (canmatrix)
  # and their E2E CRC is recomputed from the DBC attributes alone.
  add_executable(lidarwx_can_vectors device/support/can_vectors.cpp)
  target_link_libraries(lidarwx_can_vectors PRIVATE lidarwx_device)
  lidarwx_host_flags(lidarwx_can_vectors)
  add_test(NAME can_dbc_contract
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/can/test_dbc.py
            $<TARGET_FILE:lidarwx_can_vectors> ${PROJECT_SOURCE_DIR}/docs/lidarwx.dbc)
  # tools/scripts/can_timeline.py (the candump log reader) on random and mutated logs: no
  # traceback.
  add_test(NAME can_timeline_random_logs
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/can/test_can_timeline_fuzz.py)
  # The command-line tool: output shape, determinism and error messages.
  add_test(NAME cli_tests
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.py
            $<TARGET_FILE:lidarwx> ${LIDARWX_TEST_DATA_DIR})
  # The shipped models: classify, refusals, generated headers; and (slow, about 2 minutes)
  # their byte-for-byte regeneration from the committed dataset spec.
  add_test(NAME models_cli_tests
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_models.py
            $<TARGET_FILE:lidarwx> ${LIDARWX_TEST_DATA_DIR} ${PROJECT_SOURCE_DIR})
  if(TARGET lidarwx_train)
    add_test(NAME models_regenerate_byte_for_byte
      COMMAND ${PROJECT_SOURCE_DIR}/tools/scripts/regenerate-models.sh --check
              $<TARGET_FILE:lidarwx> ${CMAKE_CURRENT_BINARY_DIR}/regenerated_models)
    # 651 s in one CI run, 1,256 s in a later one on the same kind of machine (the dual
    # training is single-threaded and shares the cores with the rest of the suite).
    set_tests_properties(models_regenerate_byte_for_byte PROPERTIES TIMEOUT 2700)
  endif()
  # lidarwx convert: every input format round-trips, sequences, a real HDL-32E revolution,
  # one-line errors (docs/convert.md).
  add_test(NAME convert_cli_tests
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_convert.py
            $<TARGET_FILE:lidarwx> ${LIDARWX_TEST_DATA_DIR})
  # lidarwx replay into a loopback socket: content, order, timing ratios.
  add_test(NAME replay_cli_tests
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_replay.py
            $<TARGET_FILE:lidarwx> ${LIDARWX_TEST_DATA_DIR})
endif()

# lidarwxd end to end on loopback: simulated weather replayed over UDP, the candump log
# decoded with the DBC (E2E, counters, cycle, hysteresis), time-out, packet loss, a flood.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME daemon_loopback
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/daemon/test_daemon_loopback.py
            $<TARGET_FILE:lidarwxd> $<TARGET_FILE:lidarwx>)
  set_tests_properties(daemon_loopback PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
endif()

# lidarwxd under injected faults (tests/faults/): loops by three replayers, timestamp jumps,
# strays, reorder, loss from the start, a stall, corruption, a 10x flood, a second source.
# Serial: the checks time the daemon's reactions. The veth case needs root, ip and tcpreplay
# and skips (77, with the reason) without them unless LIDARWX_NETNS_REQUIRE=1 (CI).
if(NOT CMAKE_CROSSCOMPILING)
  set(fault_groups
    "loop_replayers:loop_plain loop_replay"
    "tcpreplay_veth:tcpreplay"
    "timestamp_jumps:jump_back_2s jump_back_30min jump_forward"
    "stray_and_reorder:stray reorder"
    "loss_and_evidence:loss_start fog_start stall"
    "corruption:corrupt corrupt_bytes"
    "flood_and_sources:flood second_source")
  foreach(group IN LISTS fault_groups)
    string(REPLACE ":" ";" parts "${group}")
    list(GET parts 0 name)
    list(GET parts 1 cases)
    separate_arguments(cases)
    add_test(NAME faults_${name}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/faults/test_fault_injection.py
              $<TARGET_FILE:lidarwxd> $<TARGET_FILE:lidarwx> ${LIDARWX_TEST_DATA_DIR} ${cases})
    set_tests_properties(faults_${name} PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
                         SKIP_RETURN_CODE 77)
  endforeach()
endif()

# lidarwxd inside the QEMU VM on vcan0: static daemon, static UDP sender, static CAN reader
# that checks E2E CRC, alive counters, cycle and WeatherValid of the status frames.
# Not in sanitized builds (static programs, see above).
if(LIDARWX_STATIC_OK AND NOT CMAKE_CROSSCOMPILING AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_executable(udp_payload_sender vm/udp_payload_sender.cpp)
  target_link_options(udp_payload_sender PRIVATE -static)
  lidarwx_host_flags(udp_payload_sender)
  add_executable(can_status_reader vm/can_status_reader.cpp)
  target_link_options(can_status_reader PRIVATE -static)
  lidarwx_host_flags(can_status_reader)
  add_test(NAME vm_daemon_vcan
    COMMAND ${PROJECT_SOURCE_DIR}/tools/scripts/vm/run-vcan-test.sh
            $<TARGET_FILE:lidarwxd_static> $<TARGET_FILE:udp_payload_sender>
            $<TARGET_FILE:can_status_reader> ${CMAKE_CURRENT_SOURCE_DIR}/vm/daemon_vcan.sh
            ${LIDARWX_TEST_DATA_DIR}/einride_strongest_400pkts.bin
            -- sh daemon_vcan.sh)
  set_tests_properties(vm_daemon_vcan PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 300 RESOURCE_LOCK qemu_vm)
endif()
