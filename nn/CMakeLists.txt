# monolss_nn: the torch-free half of the MonoLSS network and its training: torch.save files (zip
# and legacy formats), preprocessing, target encoding, augmentation, HTL, the schedule, configs.
# monolss_nn_torch: the LibTorch half (network, RoIAlign, decoding, Detector, losses, trainer).
add_library(monolss_nn
  htl.cc
  lr_schedule.cc
  pickle_reader.cc
  preprocess.cc
  torch_file.cc
  torch_file_writer.cc
  augment.cc
  batch_loader.cc
  train_config.cc
  train_frame.cc
  target_drawing.cc
  train_targets.cc
)
target_include_directories(monolss_nn PUBLIC ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_nn PUBLIC monolss_core PRIVATE PkgConfig::LIBZIP yaml-cpp)

# The LibTorch half. Torch headers stay in these .cc files and nn-internal headers.
if(MONOLSS_WITH_TORCH)
  add_library(monolss_nn_torch
    bn_folding.cc
    decode.cc
    detect_net.cc
    detector.cc
    distributed.cc
    dnnl_dense.cc
    dla34.cc
    dla_up.cc
    losses.cc
    lss.cc
    monolss_net.cc
    official_init.cc
    roi_align.cc
    state_dict.cc
    torch_tensors.cc
    train_batch.cc
    train_checkpoint.cc
    trainer.cc
  )
  target_include_directories(monolss_nn_torch PUBLIC ${MONOLSS_INCLUDE_ROOT})
  # oneDNN (the library LibTorch itself runs on) for the inference graph; linked directly, as
  # Debian's CMake package of it also demands OpenCL.
  find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp REQUIRED)
  find_library(DNNL_LIBRARY dnnl REQUIRED)
  target_include_directories(monolss_nn_torch PRIVATE ${DNNL_INCLUDE_DIR})
  target_link_libraries(monolss_nn_torch PUBLIC monolss_nn torch PRIVATE ${DNNL_LIBRARY})
  # c10d's Gloo process group (compiled into Debian's LibTorch) needs its flag and Gloo's headers.
  set_source_files_properties(distributed.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
endif()
