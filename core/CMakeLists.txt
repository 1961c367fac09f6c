add_library(monolss_core
  atomic_file.cc
  box3d.cc
  calibration.cc
  depth_error_model.cc
  detection.cc
  detection_viz.cc
  error.cc
  eval_input.cc
  eval_report.cc
  evaluator.cc
  iou.cc
  kitti_cameras.cc
  label_drawing.cc
  kitti_label.cc
  kitti_root.cc
  parallel.cc
  png_encoder.cc
  line_plot.cc
  pr_plot.cc
  progress.cc
  split.cc
  submission.cc
  synth_dataset.cc
  synth_predictions.cc
  synth_render.cc
  synth_scene.cc
  text_fields.cc
  zip_writer.cc
)
target_include_directories(monolss_core PUBLIC ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_core
  PUBLIC Eigen3::Eigen Threads::Threads opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE nlohmann_json::nlohmann_json PNG::PNG ZLIB::ZLIB PkgConfig::LIBZIP fmt::fmt)
