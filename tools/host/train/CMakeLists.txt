# Host training of the weather model (liblinear, one-vs-rest linear SVM) and its evaluation
# on the device path. Sources are globbed: one concept per file under src/.
# Cross builds without the target's liblinear-dev skip it (the tool then has no train/eval).
find_path(LIBLINEAR_INCLUDE_DIR linear.h)
find_library(LIBLINEAR_LIBRARY linear)
if(NOT LIBLINEAR_INCLUDE_DIR OR NOT LIBLINEAR_LIBRARY)
  if(CMAKE_CROSSCOMPILING)
    message(STATUS "liblinear not found for the target: lidarwx train/eval not built")
    return()
  endif()
  message(FATAL_ERROR "liblinear not found: apt-get install liblinear-dev")
endif()
file(GLOB LIDARWX_TRAIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lidarwx_train STATIC ${LIDARWX_TRAIN_SOURCES})
target_include_directories(lidarwx_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_path(EIGEN3_INCLUDE_DIR Eigen/Dense PATH_SUFFIXES eigen3 REQUIRED)
target_include_directories(lidarwx_train PRIVATE ${LIBLINEAR_INCLUDE_DIR})
target_include_directories(lidarwx_train SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIR})
find_package(PNG REQUIRED)  # the confusion-matrix picture of lidarwx eval
target_link_libraries(lidarwx_train PUBLIC lidarwx_device PRIVATE lidarwx_linux_io ${LIBLINEAR_LIBRARY} PNG::PNG)
lidarwx_host_flags(lidarwx_train)
# Training runs Eigen and liblinear over thousands of frames: optimise it in every build type
# (the results are the same bytes; tests regenerate the shipped models with the dev build).
target_compile_options(lidarwx_train PRIVATE -O2)
