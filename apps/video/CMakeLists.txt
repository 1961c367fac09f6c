# Video files (video_io.h): OpenCV's videoio in a module beside the program, monolss_video.so,
# loaded when a command needs it, so that the other commands do not pay for videoio's libraries
# at start. monolss_video_io is the loader.
add_library(monolss_video_io file_kinds.cc video_io.cc)
target_include_directories(monolss_video_io PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_video_io PUBLIC monolss_core opencv_core PRIVATE opencv_imgproc ${CMAKE_DL_LIBS})
# Where the installed program finds the module, relative to its own folder.
file(RELATIVE_PATH MONOLSS_VIDEO_MODULE_FROM_BIN /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR}/monolss/monolss_video.so)
target_compile_definitions(monolss_video_io PRIVATE MONOLSS_VIDEO_MODULE_FROM_BIN="${MONOLSS_VIDEO_MODULE_FROM_BIN}")

add_library(monolss_video MODULE opencv_video_module.cc)
target_include_directories(monolss_video PRIVATE ${MONOLSS_INCLUDE_ROOT})
find_library(AVUTIL_LIBRARY avutil REQUIRED)  # libavutil-dev: FFmpeg's log, routed by the program
target_link_libraries(monolss_video PRIVATE opencv_videoio opencv_core ${AVUTIL_LIBRARY})
set_target_properties(monolss_video PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(monolss_video_io monolss_video)
# Beside the program and the module in the build tree, as in PREFIX/lib next to lib/monolss/.
set_target_properties(monolss_video_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
