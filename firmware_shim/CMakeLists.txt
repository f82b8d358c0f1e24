# C API for C firmware (lidarwx_firmware_shim) and, on bare-metal ARM, a linked example
# image whose size is the library's real footprint.

add_library(lidarwx_firmware_shim STATIC lidarwx_c.cpp)
add_library(lidarwx::firmware_shim ALIAS lidarwx_firmware_shim)
set_target_properties(lidarwx_firmware_shim PROPERTIES EXPORT_NAME firmware_shim)
target_include_directories(lidarwx_firmware_shim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lidarwx_firmware_shim PUBLIC lidarwx_device)
lidarwx_device_flags(lidarwx_firmware_shim)
install(TARGETS lidarwx_firmware_shim EXPORT lidarwxTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/lidarwx/lidarwx_c.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lidarwx)

# The header's users are C compilers: prove it is strict C99 on every target.
enable_language(C)
add_library(lidarwx_c_header_check OBJECT c_header_check.c)
target_include_directories(lidarwx_c_header_check PRIVATE include ${PROJECT_SOURCE_DIR}/include)
set_target_properties(lidarwx_c_header_check PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(lidarwx_c_header_check PRIVATE -Wall -Wextra -Wpedantic -Werror)

if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_executable(lidarwx_m7_image m7_example.cpp)
  set_target_properties(lidarwx_m7_image PROPERTIES SUFFIX ".elf")
  target_link_libraries(lidarwx_m7_image PRIVATE lidarwx_firmware_shim)
  lidarwx_device_flags(lidarwx_m7_image)
  # The map file says which objects the footprint comes from.
  target_link_options(lidarwx_m7_image PRIVATE
    "LINKER:-Map=${CMAKE_CURRENT_BINARY_DIR}/lidarwx_m7_image.map")

  if(NOT CMAKE_SIZE)
    get_filename_component(_lidarwx_bin "${CMAKE_CXX_COMPILER}" DIRECTORY)
    find_program(CMAKE_SIZE NAMES arm-none-eabi-size HINTS "${_lidarwx_bin}" REQUIRED)
  endif()
  # Image: what the firmware pays. Libraries: per object, before --gc-sections.
  add_custom_command(TARGET lidarwx_m7_image POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E echo "lidarwx size: image (linked, --gc-sections)"
    COMMAND ${CMAKE_SIZE} $<TARGET_FILE:lidarwx_m7_image>
    COMMAND ${CMAKE_COMMAND} -E echo "lidarwx size: libraries (unlinked objects)"
    COMMAND ${CMAKE_SIZE} --totals $<TARGET_FILE:lidarwx_firmware_shim>
            $<TARGET_FILE:lidarwx_device>
    VERBATIM)
endif()
