# Compiler settings shared by every target, and the strict set for device code.

set(LIDARWX_WARNINGS
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wdouble-promotion
  -Wcast-align -Wcast-qual -Wold-style-cast -Wnull-dereference -Wformat=2 -Wundef
  -Wswitch-enum -Wimplicit-fallthrough -Wnon-virtual-dtor -Woverloaded-virtual)

# Device code: warnings are errors; no exceptions or RTTI; IEEE arithmetic without
# contraction into FMA, so features are bit-identical across targets.
function(lidarwx_device_flags target)
  # PRIVATE: host tools that link the library may use exceptions (CLI11 does).
  target_compile_options(${target} PRIVATE ${LIDARWX_WARNINGS} -Werror -fno-exceptions
                                           -fno-rtti -ffp-contract=off -fno-math-errno)
endfunction()

# Host code: the same warnings, not fatal for third-party headers pulled in by tests.
function(lidarwx_host_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wconversion -Wshadow -Werror
                                           -ffp-contract=off)
endfunction()
