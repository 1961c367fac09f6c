# The `monolss` command: a table of subcommands (main.cc), one file per subcommand. It never
# links LibTorch; `monolss train` runs the separate `monolss-train` program (apps/train/).
add_library(monolss_apps_lib STATIC
  check_submission_command.cc
  demo_command.cc
  detect_command.cc
  eval_command.cc
  eval_options_parsing.cc
  file_kinds.cc
  frame_source.cc
  interrupt_watcher.cc
  loading_memory.cc
  refine_command.cc
  refine_eval_command.cc
  refine_inputs.cc
  refine_report.cc
  submit_command.cc
  submit_record.cc
  synth_command.cc
  train_forwarding.cc
  video_io.cc
)
target_include_directories(monolss_apps_lib PUBLIC ${MONOLSS_INCLUDE_ROOT})
set_target_properties(monolss_apps_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)  # also in the Python module
target_link_libraries(monolss_apps_lib PUBLIC monolss_core monolss_eval monolss_synth monolss_geometry monolss_detect CLI11::CLI11
                      PRIVATE fmt::fmt ${CMAKE_DL_LIBS})
# Where the installed program finds the video module, relative to its own folder.
file(RELATIVE_PATH MONOLSS_VIDEO_MODULE_FROM_BIN /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR}/monolss/monolss_video.so)
target_compile_definitions(monolss_apps_lib PRIVATE MONOLSS_VIDEO_MODULE_FROM_BIN="${MONOLSS_VIDEO_MODULE_FROM_BIN}")

# Video files (apps/video_io.h): a module beside the program, loaded when a command needs it, so
# that the other commands do not pay for videoio's libraries at start.
add_library(monolss_video MODULE video/opencv_video_module.cc)
target_include_directories(monolss_video PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_video PRIVATE opencv_videoio opencv_core)
set_target_properties(monolss_video PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(monolss main.cc)
add_dependencies(monolss monolss_video)
target_link_libraries(monolss PRIVATE monolss_apps_lib glog::glog)
target_compile_definitions(monolss PRIVATE MONOLSS_VERSION="${PROJECT_VERSION}")
set_target_properties(monolss PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(MONOLSS_WITH_TORCH)
  # Training: the one program that loads LibTorch. It sits beside `monolss`, which runs it.
  add_executable(monolss-train train/train_main.cc)
  target_include_directories(monolss-train PRIVATE ${MONOLSS_INCLUDE_ROOT})
  target_link_libraries(monolss-train PRIVATE monolss_train CLI11::CLI11)
  set_target_properties(monolss-train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  add_dependencies(monolss monolss-train)
endif()
