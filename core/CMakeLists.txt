# core: the vocabulary every module shares (KITTI formats, camera, boxes, IoU, detections, errors,
# files, PNG/zip/plot writers, parallel loops), and two subsystems in their own folders:
#   eval/   monolss_eval   the devkit evaluator, its reports (table, JSON, stats, PR plots), and
#                          depth-error analysis (match to ground truth, MAE by distance, the fit)
#   synth/  monolss_synth  synthetic scenes seen by the KITTI cameras, their renderer, and
#                          detector-like predictions
add_library(monolss_core
  atomic_file.cc
  box3d.cc
  calibration.cc
  camera.cc
  crc32.cc
  detection.cc
  detection_viz.cc
  error.cc
  image_io.cc
  image_sizes.cc
  interrupt_cleanup.cc
  iou.cc
  kitti_label.cc
  kitti_root.cc
  label_drawing.cc
  line_plot.cc
  output_file.cc
  output_set.cc
  parallel.cc
  png_encoder.cc
  progress.cc
  run_paths.cc
  split.cc
  submission.cc
  text_fields.cc
  yaml_keys.cc
  zip_writer.cc
)
target_include_directories(monolss_core PUBLIC ${MONOLSS_PUBLIC_INCLUDES})
target_link_libraries(monolss_core
  PUBLIC Eigen3::Eigen Threads::Threads opencv_core opencv_imgproc
  PRIVATE nlohmann_json::nlohmann_json PNG::PNG JPEG::JPEG ZLIB::ZLIB PkgConfig::LIBZIP fmt::fmt yaml-cpp)

add_library(monolss_eval
  eval/depth_error_model.cc
  eval/eval_input.cc
  eval/eval_report.cc
  eval/evaluator.cc
  eval/pr_plot.cc
)
target_link_libraries(monolss_eval PUBLIC monolss_core PRIVATE nlohmann_json::nlohmann_json fmt::fmt)

add_library(monolss_synth
  synth/kitti_cameras.cc
  synth/synth_dataset.cc
  synth/synth_predictions.cc
  synth/synth_render.cc
  synth/synth_scene.cc
)
target_link_libraries(monolss_synth PUBLIC monolss_core monolss_eval PRIVATE fmt::fmt)
