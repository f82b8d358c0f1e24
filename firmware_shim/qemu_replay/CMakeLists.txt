# Golden replay of recorded packet streams through the C task API (replay_main.cpp): one
# program per stream, the stream linked in with .incbin. Host builds (dev, aarch64): the
# program prints to stdout; the bare-metal build (arm-m7): an image for QEMU's mps2-an500
# (startup_mps2.S, mps2_an500.ld, semihosting). Every build's ctest compares the output
# with the same committed file, tests/data/m7/<stream>.expected.txt (compare_output.py).
# Regenerate those from the host build: cmake --build build/dev --target replay_golden_update
# Tests name python by its path: ctest would run an imported executable target under the
# aarch64 build's emulator.

# Host builds without tests (fuzz preset) have no use for them.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic" AND (LIDARWX_DEVICE_ONLY OR NOT LIDARWX_BUILD_TESTS))
  return()
endif()

enable_language(ASM)
set(_replay_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_data ${PROJECT_SOURCE_DIR}/tests/data)
# name|recording|model: the real clear strongest recording, and simulated weather
# (tools/scripts/m7-golden-streams.sh, tests/data/NOTICE).
set(LIDARWX_REPLAY_STREAMS
  "strongest_clear|${_data}/einride_strongest_400pkts.bin|strongest"
  "strongest_fog|${_data}/m7/strongest_fog.pcap|strongest"
  "dual_clear|${_data}/m7/dual_clear.pcap|dual"
  "dual_rain|${_data}/m7/dual_rain.pcap|dual")

set(_bare_metal OFF)
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(_bare_metal ON)
  find_program(LIDARWX_QEMU_SYSTEM_ARM qemu-system-arm)
  set(LIDARWX_QEMU_MPS2_ARGS -M mps2-an500 -nographic -monitor none -serial none
      -chardev stdio,id=semihosting -semihosting-config enable=on,target=native,chardev=semihosting
      -icount shift=0)
  set(_port port_mps2.cpp)
else()
  set(_port port_host.cpp)
endif()

# The driver once per build, linked into every stream's program.
add_library(lidarwx_replay_driver OBJECT replay_main.cpp ${_port})
target_link_libraries(lidarwx_replay_driver PUBLIC lidarwx_firmware_shim)
lidarwx_device_flags(lidarwx_replay_driver)

set(_update_commands)
set(_update_targets)
foreach(_entry IN LISTS LIDARWX_REPLAY_STREAMS)
  string(REPLACE "|" ";" _fields "${_entry}")
  list(GET _fields 0 _name)
  list(GET _fields 1 _recording)
  list(GET _fields 2 _model)
  set(_stream ${CMAKE_CURRENT_BINARY_DIR}/${_name}.lwxs)
  add_custom_command(OUTPUT ${_stream}
    COMMAND Python3::Interpreter ${_replay_dir}/make_stream.py ${_recording} ${_stream}
            --name ${_name} --model ${_model}
    DEPENDS ${_replay_dir}/make_stream.py ${_recording}
    COMMENT "Replay stream ${_name}" VERBATIM)
  set(LIDARWX_STREAM_NAME ${_name})
  set(LIDARWX_STREAM_FILE ${_stream})
  set(_asm ${CMAKE_CURRENT_BINARY_DIR}/${_name}_stream.S)
  configure_file(${_replay_dir}/stream.S.in ${_asm} @ONLY)
  set_source_files_properties(${_asm} PROPERTIES OBJECT_DEPENDS ${_stream})
  set(_expected ${_data}/m7/${_name}.expected.txt)
  if(_bare_metal)
    set(_target lidarwx_m7_qemu_replay_${_name})
    # The assembly files here, not in the driver: its device flags are C++ flags.
    add_executable(${_target} ${_replay_dir}/startup_mps2.S ${_asm})
    set_target_properties(${_target} PROPERTIES SUFFIX ".elf" LINKER_LANGUAGE CXX)
    target_link_libraries(${_target} PRIVATE lidarwx_replay_driver)
    # noexecstack: newlib's memset.o has no .note.GNU-stack (a linker warning otherwise).
    target_link_options(${_target} PRIVATE -nostartfiles -T${_replay_dir}/mps2_an500.ld
      "LINKER:-z,noexecstack"
      "LINKER:-Map=${CMAKE_CURRENT_BINARY_DIR}/${_target}.map")
    set_target_properties(${_target} PROPERTIES LINK_DEPENDS ${_replay_dir}/mps2_an500.ld)
    if(LIDARWX_QEMU_SYSTEM_ARM)
      # Semihosting output to stdout (QEMU's default is stderr). -icount shift=0: one
      # instruction per ns of virtual time, so the image's timer counts instructions (its
      # "measure:" lines, left out of the comparison).
      add_test(NAME replay_golden_${_name}_qemu_m7
        COMMAND ${Python3_EXECUTABLE} ${_replay_dir}/compare_output.py ${_expected} --
                ${LIDARWX_QEMU_SYSTEM_ARM} ${LIDARWX_QEMU_MPS2_ARGS}
                -kernel $<TARGET_FILE:${_target}>)
      set_tests_properties(replay_golden_${_name}_qemu_m7 PROPERTIES TIMEOUT 300)
    endif()
  elseif(LIDARWX_BUILD_TESTS AND NOT LIDARWX_DEVICE_ONLY)
    set(_target lidarwx_replay_${_name})
    add_executable(${_target} ${_asm})
    set_target_properties(${_target} PROPERTIES LINKER_LANGUAGE CXX)
    target_link_libraries(${_target} PRIVATE lidarwx_replay_driver)
    # aarch64: through qemu-user, as ctest runs that build's other tests.
    add_test(NAME replay_golden_${_name}
      COMMAND ${Python3_EXECUTABLE} ${_replay_dir}/compare_output.py ${_expected} --
              ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:${_target}>)
    list(APPEND _update_targets ${_target})
    list(APPEND _update_commands
      COMMAND Python3::Interpreter ${_replay_dir}/compare_output.py ${_expected} --update --
              $<TARGET_FILE:${_target}>)
  endif()
endforeach()

# The comparison must be able to fail: the first stream's program against the second
# stream's expected output must be reported as a difference (not as any other failure).
if(_bare_metal AND LIDARWX_QEMU_SYSTEM_ARM)
  add_test(NAME replay_golden_reports_differences_qemu_m7
    COMMAND ${Python3_EXECUTABLE} ${_replay_dir}/compare_output.py
            ${_data}/m7/strongest_fog.expected.txt --
            ${LIDARWX_QEMU_SYSTEM_ARM} ${LIDARWX_QEMU_MPS2_ARGS}
            -kernel $<TARGET_FILE:lidarwx_m7_qemu_replay_strongest_clear>)
  set_tests_properties(replay_golden_reports_differences_qemu_m7 PROPERTIES
    PASS_REGULAR_EXPRESSION "compare_output: output differs from")
elseif(TARGET lidarwx_replay_strongest_clear)
  add_test(NAME replay_golden_reports_differences
    COMMAND ${Python3_EXECUTABLE} ${_replay_dir}/compare_output.py
            ${_data}/m7/strongest_fog.expected.txt --
            ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:lidarwx_replay_strongest_clear>)
  set_tests_properties(replay_golden_reports_differences PROPERTIES
    PASS_REGULAR_EXPRESSION "compare_output: output differs from")
endif()

if(_update_commands AND NOT CMAKE_CROSSCOMPILING)
  add_custom_target(replay_golden_update ${_update_commands}
    COMMENT "Rewriting tests/data/m7/*.expected.txt from the host replay programs" VERBATIM)
  add_dependencies(replay_golden_update ${_update_targets})
endif()
