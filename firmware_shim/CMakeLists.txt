# C API for C firmware (lidarwx_firmware_shim): the sensor pipeline alone (lidarwx_c.h) and
# the whole task (lidarwx_task.h) with the shipped models, one object each so the linker
# takes only what an image names. On bare-metal ARM, a linked example image of the whole
# task whose size is the product's real footprint.

add_library(lidarwx_firmware_shim STATIC
  lidarwx_c.cpp
  lidarwx_task.cpp
  model_vlp16_dual.cpp
  model_vlp16_strongest.cpp)
add_library(lidarwx::firmware_shim ALIAS lidarwx_firmware_shim)
set_target_properties(lidarwx_firmware_shim PROPERTIES EXPORT_NAME firmware_shim)
target_include_directories(lidarwx_firmware_shim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidarwx_firmware_shim PUBLIC lidarwx_device)
lidarwx_device_flags(lidarwx_firmware_shim)
install(TARGETS lidarwx_firmware_shim EXPORT lidarwxTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/lidarwx/lidarwx_c.h include/lidarwx/lidarwx_task.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lidarwx)

# The header's users are C compilers: prove it is strict C99 on every target.
enable_language(C)
add_library(lidarwx_c_header_check OBJECT c_header_check.c)
target_include_directories(lidarwx_c_header_check PRIVATE include ${PROJECT_SOURCE_DIR}/include)
set_target_properties(lidarwx_c_header_check PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(lidarwx_c_header_check PRIVATE -Wall -Wextra -Wpedantic -Werror)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  if(NOT CMAKE_SIZE)
    get_filename_component(_lidarwx_bin "${CMAKE_CXX_COMPILER}" DIRECTORY)
    find_program(CMAKE_SIZE NAMES arm-none-eabi-size HINTS "${_lidarwx_bin}" REQUIRED)
  endif()
  # lidarwx_m7_image: the whole task with the shipped strongest model, what the firmware
  # pays. lidarwx_m7_pipeline_image: the sensor pipeline alone, for the breakdown.
  foreach(_image lidarwx_m7_image lidarwx_m7_pipeline_image)
    if(_image STREQUAL "lidarwx_m7_image")
      add_executable(${_image} m7_example.cpp)
    else()
      add_executable(${_image} m7_pipeline_example.cpp)
    endif()
    set_target_properties(${_image} PROPERTIES SUFFIX ".elf")
    target_link_libraries(${_image} PRIVATE lidarwx_firmware_shim)
    lidarwx_device_flags(${_image})
    # The map file says which objects the footprint comes from.
    target_link_options(${_image} PRIVATE
      "LINKER:-Map=${CMAKE_CURRENT_BINARY_DIR}/${_image}.map")
    add_custom_command(TARGET ${_image} POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E echo "lidarwx size: ${_image} (linked, --gc-sections)"
      COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${_image}>
      VERBATIM)
  endforeach()
  # Libraries: per object, before --gc-sections.
  add_custom_command(TARGET lidarwx_m7_image POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E echo "lidarwx size: libraries (unlinked objects)"
    COMMAND ${CMAKE_SIZE} --totals $<TARGET_FILE:lidarwx_firmware_shim>
            $<TARGET_FILE:lidarwx_device>
    VERBATIM)
endif()

# Golden replay programs: host and aarch64 tests, and the Cortex-M7 image under QEMU.
add_subdirectory(qemu_replay)
