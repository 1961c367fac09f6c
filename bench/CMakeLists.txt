add_executable(monolss_eval_bench eval_bench.cc)
target_include_directories(monolss_eval_bench PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_eval_bench PRIVATE monolss_eval)

add_executable(monolss_synth_bench synth_bench.cc)
target_include_directories(monolss_synth_bench PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_synth_bench PRIVATE monolss_synth)

if(MONOLSS_WITH_TORCH)
  add_executable(monolss_detect_bench detect_bench.cc)
  target_include_directories(monolss_detect_bench PRIVATE ${MONOLSS_INCLUDE_ROOT})
  target_link_libraries(monolss_detect_bench PRIVATE monolss_train monolss_detect opencv_imgcodecs opencv_imgproc)
  # ATen's inline code calls OpenMP; linked only, as -fopenmp would not take the torch header.
  target_link_options(monolss_detect_bench PRIVATE ${OpenMP_CXX_FLAGS})
  monolss_use_torch_pch(monolss_detect_bench)
endif()

add_executable(monolss_refine_bench refine_bench.cc)
target_include_directories(monolss_refine_bench PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_refine_bench PRIVATE monolss_pipeline)

if(MONOLSS_WITH_TORCH)
  add_executable(monolss_train_bench train_bench.cc)
  target_include_directories(monolss_train_bench PRIVATE ${MONOLSS_INCLUDE_ROOT})
  target_link_libraries(monolss_train_bench PRIVATE monolss_train opencv_imgcodecs)
  monolss_use_torch_pch(monolss_train_bench)
endif()

add_executable(monolss_process_bench process_bench.cc)
target_include_directories(monolss_process_bench PRIVATE ${MONOLSS_INCLUDE_ROOT})

add_executable(monolss_winograd_bench winograd_bench.cc)
target_include_directories(monolss_winograd_bench PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_winograd_bench PRIVATE monolss_detect OpenMP::OpenMP_CXX)
