add_library(monolss_core
  atomic_file.cc
  box3d.cc
  calibration.cc
  error.cc
  eval_input.cc
  eval_report.cc
  evaluator.cc
  example_dataset.cc
  iou.cc
  kitti_label.cc
  kitti_root.cc
  parallel.cc
  pr_plot.cc
  split.cc
  text_fields.cc
)
target_include_directories(monolss_core PUBLIC ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_core
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
