# Weather simulator: physics, scenes, packet round trips (added by tests/CMakeLists.txt,
# which provides lidarwx_test and the test support).
file(GLOB LIDARWX_SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
lidarwx_test(lidarwx_sim_tests HOST ${LIDARWX_SIM_TEST_SOURCES})
target_link_libraries(lidarwx_sim_tests PRIVATE lidarwx_sim lidarwx_toml_guard)
