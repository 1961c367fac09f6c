# libFuzzer targets; configure with the "fuzz" preset (clang). Run e.g.
#   build/fuzz/tests/fuzz/kitti_parsers_fuzzer -max_total_time=60
function(monolss_add_fuzzer name library)
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${MONOLSS_INCLUDE_ROOT})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${library})
endfunction()

monolss_add_fuzzer(kitti_parsers_fuzzer monolss_core)
monolss_add_fuzzer(torch_file_fuzzer monolss_torchio)
monolss_add_fuzzer(sidecar_fuzzer monolss_core)
monolss_add_fuzzer(submission_zip_fuzzer monolss_core)
