# Host command-line tools.
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
add_subdirectory(simulator)
add_subdirectory(trainer)

add_executable(lidarwx
  lidarwx/main.cpp
  lidarwx/pipeline_options.cpp
  lidarwx/recording_run.cpp
  lidarwx/cmd_decode.cpp
  lidarwx/cmd_features.cpp
  lidarwx/cmd_simulate.cpp
  lidarwx/cmd_dataset.cpp
  lidarwx/cmd_classify.cpp
  lidarwx/cmd_model_header.cpp
  lidarwx/default_models.cpp
  lidarwx/cmd_replay.cpp)
target_include_directories(lidarwx PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/lidarwx)
target_link_libraries(lidarwx PRIVATE lidarwx_sim lidarwx_linux lidarwx_device)
if(TARGET lidarwx_train)
  target_sources(lidarwx PRIVATE lidarwx/cmd_train.cpp lidarwx/cmd_eval.cpp)
  target_link_libraries(lidarwx PRIVATE lidarwx_train)
  target_compile_definitions(lidarwx PRIVATE LIDARWX_HAVE_TRAINER=1)
endif()
lidarwx_host_flags(lidarwx)
install(TARGETS lidarwx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
