# The `monolss` command: a table of subcommands (main.cc), one file per subcommand, each mapping
# its options onto a pipeline (apps/pipeline) and printing what it returns. It never links
# LibTorch; `monolss train` runs the separate `monolss-train` program.
add_executable(monolss
  check_submission_command.cc
  demo_command.cc
  detect_command.cc
  eval_command.cc
  eval_options_parsing.cc
  interrupt_watcher.cc
  loading_memory.cc
  main.cc
  refine_command.cc
  refine_eval_command.cc
  refine_options.cc
  submit_command.cc
  synth_command.cc
  train_forwarding.cc
)
target_include_directories(monolss PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss PRIVATE monolss_pipeline monolss_video_io monolss_synth CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json glog::glog ${CMAKE_DL_LIBS})
target_compile_definitions(monolss PRIVATE MONOLSS_VERSION="${PROJECT_VERSION}")
set_target_properties(monolss PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# CLI11 2.1 builds its validators and their std::function code in every file that includes it
# (15 s a file at -O3): the commands are compiled as one file, which does that once.
set_target_properties(monolss PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
if(MONOLSS_SANITIZE)
  # Its work is the libraries'; unoptimised, the sanitizer build compiles it in half the time.
  target_compile_options(monolss PRIVATE -O0)
endif()
