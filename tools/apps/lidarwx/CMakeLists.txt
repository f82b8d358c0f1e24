# The lidarwx command-line tool (decode, features, simulate, dataset, train, eval, classify,
# model-header, replay, convert).
add_executable(lidarwx
  main.cpp
  pipeline_options.cpp
  recording_run.cpp
  cmd_decode.cpp
  cmd_features.cpp
  cmd_simulate.cpp
  cmd_dataset.cpp
  cmd_classify.cpp
  cmd_model_header.cpp
  default_models.cpp
  cmd_replay.cpp
  cmd_convert.cpp)
target_include_directories(lidarwx PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lidarwx PRIVATE lidarwx_sim lidarwx_linux lidarwx_linux_io lidarwx_device)
if(TARGET lidarwx_train)
  target_sources(lidarwx PRIVATE cmd_train.cpp cmd_eval.cpp coverage_table.cpp)
  target_link_libraries(lidarwx PRIVATE lidarwx_train)
  target_compile_definitions(lidarwx PRIVATE LIDARWX_HAVE_TRAINER=1)
endif()
lidarwx_host_flags(lidarwx)
install(TARGETS lidarwx RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
