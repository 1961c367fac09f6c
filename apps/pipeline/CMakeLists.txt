# monolss_pipeline: the pipelines under the command line and Python (namespace monolss::pipeline),
# each a typed options struct with Validate(), one Run function and a result. No CLI11.
add_library(monolss_pipeline
  demo.cc
  detection.cc
  evaluation.cc
  frame_source.cc
  own_frames.cc
  refine_evaluation.cc
  refine_report.cc
  refinement.cc
  submission.cc
  submit_record.cc
  synthetic.cc
)
target_include_directories(monolss_pipeline PUBLIC ${MONOLSS_PUBLIC_INCLUDES} PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_pipeline PUBLIC monolss_core monolss_eval monolss_geometry monolss_detect
                      PRIVATE monolss_video_io monolss_synth nlohmann_json::nlohmann_json fmt::fmt)
