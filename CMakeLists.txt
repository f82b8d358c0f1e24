cmake_minimum_required(VERSION 3.22)
project(lidarwx VERSION 0.1.0 DESCRIPTION "Lidar weather status library" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# A bare-metal toolchain file sets LIDARWX_DEVICE_ONLY: only the device library and the
# firmware shim are built there.
option(LIDARWX_DEVICE_ONLY "Build only the device library and the firmware shim" OFF)
option(LIDARWX_BUILD_TESTS "Build the unit tests" ON)
option(LIDARWX_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(LIDARWX_BUILD_FUZZERS "Build the libFuzzer targets (clang; adds ASan and UBSan)" OFF)
option(LIDARWX_SANITIZE "Build everything with AddressSanitizer and UBSan (preset asan)" OFF)
option(LIDARWX_CLANG_TIDY "clang-tidy (.clang-tidy) on the device code as it compiles (host builds)" ON)
option(LIDARWX_USE_SYSTEM_GTEST "Use an installed GoogleTest instead of /usr/src/googletest" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LidarwxWarnings)
include(GNUInstallDirs)

# Sanitized builds (the fuzzers, preset asan): every target, so a finding anywhere aborts.
# Such builds cannot link static programs (ASan has no static runtime): see LIDARWX_STATIC_OK.
if(LIDARWX_BUILD_FUZZERS OR LIDARWX_SANITIZE)
  set(LIDARWX_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
                              -fno-omit-frame-pointer -g)
  add_compile_options(${LIDARWX_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
  set(LIDARWX_STATIC_OK OFF)
  if(LIDARWX_BUILD_FUZZERS)
    # Coverage instrumentation in every library, not only in the fuzz targets' own files:
    # without it libFuzzer sees a dozen edges and mutates blind.
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
else()
  set(LIDARWX_STATIC_OK ON)
endif()

# ---- device library: no heap, no exceptions, no RTTI, no clock ---------------------------
add_library(lidarwx_device STATIC
  lib/can_messages.cpp
  lib/crc32.cpp
  lib/cyclic_task.cpp
  lib/e2e_profile1.cpp
  lib/features.cpp
  lib/isolated_returns.cpp
  lib/revolution_returns.cpp
  lib/names.cpp
  lib/novelty_detector.cpp
  lib/roi.cpp
  lib/roi_return_test.cpp
  lib/sensor_detector.cpp
  lib/sensor_model.cpp
  lib/sensor_pipeline.cpp
  lib/vlp16_decoder.cpp
  lib/vlp16_encoder.cpp
  lib/weather_hysteresis.cpp
  lib/weather_model.cpp
  lib/weather_status.cpp
)
add_library(lidarwx::device ALIAS lidarwx_device)
# LIDARWX_ASSERT (include/lidarwx/assert.hpp): internal invariants, checked in the builds
# that test (dev, asan, fuzz presets), compiled out in Release and MinSizeRel.
set(LIDARWX_ASSERTS "auto" CACHE STRING
    "LIDARWX_ASSERT checks: ON, OFF, or auto (on in Debug and RelWithDebInfo builds)")
if(LIDARWX_ASSERTS STREQUAL "auto")
  target_compile_definitions(lidarwx_device PUBLIC
    $<$<CONFIG:Debug,RelWithDebInfo>:LIDARWX_ENABLE_ASSERTS>)
elseif(LIDARWX_ASSERTS)
  target_compile_definitions(lidarwx_device PUBLIC LIDARWX_ENABLE_ASSERTS)
endif()
# Sine/cosine (include/lidarwx/trig_table.hpp): the 36 KB quarter-wave table, or compact
# tables of 3.4 KB that return the same bits at a few more instructions per lookup
# (docs/performance.md, "Flash"). PUBLIC: every user of the header must see the same choice.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(LIDARWX_COMPACT_TRIG_DEFAULT ON)
else()
  set(LIDARWX_COMPACT_TRIG_DEFAULT OFF)
endif()
option(LIDARWX_COMPACT_TRIG "Compact sine/cosine tables (default ON on bare-metal builds)"
       ${LIDARWX_COMPACT_TRIG_DEFAULT})
if(LIDARWX_COMPACT_TRIG)
  target_compile_definitions(lidarwx_device PUBLIC LIDARWX_COMPACT_TRIG)
endif()
set_target_properties(lidarwx_device PROPERTIES OUTPUT_NAME lidarwx EXPORT_NAME device)
target_include_directories(lidarwx_device PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(lidarwx_device PUBLIC cxx_std_17)
lidarwx_device_flags(lidarwx_device)

# Fails the build when heap, exception or dynamic-container constructs appear in device code.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_custom_target(lidarwx_check_device_code ALL
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_device_code.py
          ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Checking device code for heap, exception, RTTI and clock constructs"
  VERBATIM)
add_dependencies(lidarwx_device lidarwx_check_device_code)

# ctest: the host tests (tests/) and, in every build, the golden replay programs
# (firmware_shim/qemu_replay/; on bare metal, the Cortex-M7 image under qemu-system-arm).
if(LIDARWX_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(firmware_shim)

# clang-tidy on every device source as it compiles: a finding fails the build
# (.clang-tidy: WarningsAsErrors). Host builds only: a cross build's flags are not clang's,
# and the sanitized and fuzz builds compile the same sources again. LIDARWX_CLANG_TIDY=OFF
# (presets release, asan, fuzz, cross) for faster rebuilds.
if(LIDARWX_CLANG_TIDY AND NOT CMAKE_CROSSCOMPILING AND NOT LIDARWX_SANITIZE
   AND NOT LIDARWX_BUILD_FUZZERS)
  find_program(LIDARWX_CLANG_TIDY_EXE NAMES clang-tidy clang-tidy-14 REQUIRED)
  set_target_properties(lidarwx_device lidarwx_firmware_shim PROPERTIES CXX_CLANG_TIDY
    "${LIDARWX_CLANG_TIDY_EXE};--quiet;--extra-arg=-Wno-unknown-warning-option")
  if(TARGET lidarwx_replay_driver)  # the golden replay driver, firmware_shim/qemu_replay/
    set_target_properties(lidarwx_replay_driver PROPERTIES CXX_CLANG_TIDY
      "${LIDARWX_CLANG_TIDY_EXE};--quiet;--extra-arg=-Wno-unknown-warning-option")
  endif()
endif()

# Layout of the device code (.clang-format): the test format_check fails on any difference,
# the target `format` rewrites the files. Generated model headers are left as generated.
find_program(LIDARWX_CLANG_FORMAT_EXE NAMES clang-format clang-format-14)
file(GLOB_RECURSE LIDARWX_FORMATTED_SOURCES CONFIGURE_DEPENDS
  lib/*.cpp include/*.hpp include/*.h firmware_shim/*.cpp firmware_shim/*.hpp
  firmware_shim/*.h firmware_shim/*.c)
list(FILTER LIDARWX_FORMATTED_SOURCES EXCLUDE REGEX "/include/lidarwx/models/")
if(LIDARWX_CLANG_FORMAT_EXE)
  add_custom_target(format
    COMMAND ${LIDARWX_CLANG_FORMAT_EXE} -i ${LIDARWX_FORMATTED_SOURCES}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "clang-format over the device code" VERBATIM)
endif()

if(NOT LIDARWX_DEVICE_ONLY)
  add_subdirectory(platform/linux)
  add_subdirectory(tools)
  if(LIDARWX_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
    if(LIDARWX_CLANG_FORMAT_EXE)
      add_test(NAME format_check
        COMMAND ${LIDARWX_CLANG_FORMAT_EXE} --dry-run -Werror ${LIDARWX_FORMATTED_SOURCES}
        WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
      # The check must be able to fail: a misformatted fixture with the same style file.
      add_test(NAME format_check_reports_findings
        COMMAND ${LIDARWX_CLANG_FORMAT_EXE} --dry-run -Werror
                --style=file:${CMAKE_CURRENT_SOURCE_DIR}/.clang-format
                ${CMAKE_CURRENT_SOURCE_DIR}/tests/format_fixture/misformatted.cpp)
      set_tests_properties(format_check_reports_findings PROPERTIES WILL_FAIL TRUE)
    endif()
  endif()
  if(LIDARWX_BUILD_FUZZERS)
    add_subdirectory(tests/fuzz)
  endif()
  if(LIDARWX_BUILD_BENCHMARKS AND NOT CMAKE_CROSSCOMPILING)
    add_subdirectory(bench)
  endif()
endif()

# ---- install and CMake package ------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS lidarwx_device EXPORT lidarwxTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/lidarwx DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT lidarwxTargets NAMESPACE lidarwx::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lidarwx)
configure_package_config_file(cmake/lidarwxConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/lidarwxConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lidarwx)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lidarwxConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lidarwxConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/lidarwxConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/lidarwx)
