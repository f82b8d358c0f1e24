# Host training and evaluation of the weather model (liblinear); added by
# tests/CMakeLists.txt, which provides lidarwx_test and the test support.
file(GLOB LIDARWX_TRAIN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
lidarwx_test(lidarwx_train_tests ${LIDARWX_TRAIN_TEST_SOURCES})
target_link_libraries(lidarwx_train_tests PRIVATE lidarwx_train)
