# The top floor, above {geometry, nn}:
#   video/     the video plug-in loader (monolss_video_io) and the plug-in itself (monolss_video.so)
#   pipeline/  monolss_pipeline: the typed pipelines (refinement, detection, evaluation, submission)
#   cli/       the `monolss` program: argument parsing, printing, signals; one file per subcommand
#   python/    the `monolss` Python module over the same pipelines
#   train/     `monolss-train`, the one program that loads LibTorch (`monolss train` runs it)
add_subdirectory(video)
add_subdirectory(pipeline)
add_subdirectory(cli)

if(MONOLSS_WITH_TORCH)
  add_executable(monolss-train train/train_main.cc)
  target_include_directories(monolss-train PRIVATE ${MONOLSS_INCLUDE_ROOT})
  target_link_libraries(monolss-train PRIVATE monolss_train CLI11::CLI11)
  target_compile_definitions(monolss-train PRIVATE MONOLSS_VERSION="${PROJECT_VERSION}")
  monolss_use_torch_pch(monolss-train)
  set_target_properties(monolss-train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_dependencies(monolss monolss-train)
endif()
