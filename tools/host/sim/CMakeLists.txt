# Weather simulator (host only): recordings or ray-cast road scenes in, weather applied,
# VLP-16 packets out through the library's own encoder. Sources are globbed: one concept
# per file under src/, headers under include/lidarwx/sim/.
file(GLOB LIDARWX_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lidarwx_sim STATIC ${LIDARWX_SIM_SOURCES})
target_include_directories(lidarwx_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lidarwx_sim PUBLIC lidarwx_linux lidarwx_device PRIVATE lidarwx_toml_guard)
lidarwx_host_flags(lidarwx_sim)
# Datasets are thousands of simulated revolutions: optimise in every build type (same bytes).
target_compile_options(lidarwx_sim PRIVATE -O2)
