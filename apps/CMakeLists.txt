# The `monolss` command: a table of subcommands (main.cc), one file per subcommand.
add_library(monolss_apps_lib STATIC
  check_submission_command.cc
  demo_command.cc
  eval_command.cc
  eval_options_parsing.cc
  refine_command.cc
  refine_eval_command.cc
  refine_inputs.cc
  refine_report.cc
  synth_command.cc
)
if(MONOLSS_WITH_TORCH)
  target_sources(monolss_apps_lib PRIVATE detect_command.cc submit_command.cc train_command.cc)
  target_link_libraries(monolss_apps_lib PUBLIC monolss_nn_torch)
  target_compile_definitions(monolss_apps_lib PUBLIC MONOLSS_HAVE_TORCH)
endif()
target_include_directories(monolss_apps_lib PUBLIC ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_apps_lib PUBLIC monolss_core monolss_geometry monolss_nn CLI11::CLI11)

add_executable(monolss main.cc)
target_link_libraries(monolss PRIVATE monolss_apps_lib)
set_target_properties(monolss PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
