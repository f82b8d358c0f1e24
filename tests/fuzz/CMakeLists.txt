# libFuzzer targets (clang only, preset "fuzz"), with ASan and UBSan on the whole tree.
add_executable(fuzz_datagrams fuzz_datagrams.cpp)
target_link_libraries(fuzz_datagrams PRIVATE lidarwx_linux lidarwx_device)
target_compile_options(fuzz_datagrams PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_datagrams PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_capture_frames fuzz_capture_frames.cpp)
target_link_libraries(fuzz_capture_frames PRIVATE lidarwx_linux)
target_compile_options(fuzz_capture_frames PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_capture_frames PRIVATE -fsanitize=fuzzer)

# Parsers of files the tools read: model files, the daemon configuration, dataset specs,
# frames.csv. Seed corpora in tests/fuzz/corpus/<target>/ (tools/scripts/fuzz.sh).
function(lidarwx_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
lidarwx_fuzzer(fuzz_model_file lidarwx_device)
lidarwx_fuzzer(fuzz_daemon_config lidarwxd_config)
lidarwx_fuzzer(fuzz_dataset_spec lidarwx_sim)
if(TARGET lidarwx_train)
  lidarwx_fuzzer(fuzz_frames_csv lidarwx_train)
endif()
