# Bare-metal Cortex-M7 (hard float, double-precision FPU) with newlib-nano.
# Usage: cmake -S . -B build/arm-m7 -DCMAKE_TOOLCHAIN_FILE=toolchains/arm-none-eabi.cmake
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
# No startup code or linker script of ours, so compiler checks must not link.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

# Specs go on compile lines too: nano.specs selects newlib-nano's headers.
set(_lidarwx_m7 "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
set(_lidarwx_m7 "${_lidarwx_m7} -ffunction-sections -fdata-sections")
# Call graph with each frame's size next to every object (*.ci): the input of
# tools/scripts/stack_bound.py, the worst-case stack bound. Changes no code.
set(_lidarwx_m7 "${_lidarwx_m7} -fcallgraph-info=su")
set(_lidarwx_m7 "${_lidarwx_m7} --specs=nano.specs --specs=nosys.specs")
set(CMAKE_C_FLAGS_INIT "${_lidarwx_m7}")
set(CMAKE_CXX_FLAGS_INIT "${_lidarwx_m7} -fno-exceptions -fno-rtti")
set(CMAKE_ASM_FLAGS_INIT "${_lidarwx_m7}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,--gc-sections")

# Host tools (python for the device-code check) from the host; nothing else from it.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# No OS, sockets or pcap here: build the device library and the firmware shim only.
set(LIDARWX_DEVICE_ONLY ON CACHE BOOL "" FORCE)
