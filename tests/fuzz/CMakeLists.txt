# libFuzzer targets (clang only, preset "fuzz"), with ASan and UBSan on the whole tree.
add_executable(fuzz_datagrams fuzz_datagrams.cpp)
target_link_libraries(fuzz_datagrams PRIVATE lidarwx_linux lidarwx_device)
target_compile_options(fuzz_datagrams PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_datagrams PRIVATE -fsanitize=fuzzer)

add_executable(fuzz_capture_frames fuzz_capture_frames.cpp)
target_link_libraries(fuzz_capture_frames PRIVATE lidarwx_linux)
target_compile_options(fuzz_capture_frames PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_capture_frames PRIVATE -fsanitize=fuzzer)
