# libFuzzer targets; configure with the "fuzz" preset (clang). Run e.g.
#   build/fuzz/tests/fuzz/kitti_parsers_fuzzer -max_total_time=60
add_executable(kitti_parsers_fuzzer kitti_parsers_fuzzer.cc)
target_include_directories(kitti_parsers_fuzzer PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_compile_options(kitti_parsers_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(kitti_parsers_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(kitti_parsers_fuzzer PRIVATE monolss_core)

add_executable(torch_file_fuzzer torch_file_fuzzer.cc)
target_include_directories(torch_file_fuzzer PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_compile_options(torch_file_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(torch_file_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(torch_file_fuzzer PRIVATE monolss_torchio)

add_executable(sidecar_fuzzer sidecar_fuzzer.cc)
target_include_directories(sidecar_fuzzer PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_compile_options(sidecar_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(sidecar_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(sidecar_fuzzer PRIVATE monolss_core)

add_executable(submission_zip_fuzzer submission_zip_fuzzer.cc)
target_include_directories(submission_zip_fuzzer PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_compile_options(submission_zip_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(submission_zip_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(submission_zip_fuzzer PRIVATE monolss_core)
