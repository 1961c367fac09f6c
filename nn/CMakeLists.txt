# nn: the MonoLSS network, in three libraries by what they need.
#   torchio/      monolss_torchio      torch.save files and state_dicts (no LibTorch)
#   detect/       monolss_detect       the inference engine and Detector (oneDNN, no LibTorch)
#   train/data/   monolss_train_data   training's torch-free half: frames, targets, augmentation,
#                                      batches, config, schedule, HTL
#   train/        monolss_train        the LibTorch network, losses, LSS, trainer, checkpoints,
#                                      distributed training (the only part that needs LibTorch)
add_library(monolss_torchio
  torchio/pickle_reader.cc
  torchio/state_dict.cc
  torchio/torch_file.cc
  torchio/torch_file_writer.cc
)
target_include_directories(monolss_torchio PUBLIC ${MONOLSS_PUBLIC_INCLUDES})
target_link_libraries(monolss_torchio PUBLIC monolss_core PRIVATE PkgConfig::LIBZIP)

# oneDNN (Debian's libdnnl, the library LibTorch itself runs on), linked directly: Debian's CMake
# package of it also demands OpenCL.
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.hpp REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)

add_library(monolss_detect
  detect/camera_view.cc
  detect/decode.cc
  detect/dense_graph.cc
  detect/detector.cc
  detect/memory_estimate.cc
  detect/heads.cc
  detect/network.cc
  detect/network_weights.cc
  detect/peaks.cc
  detect/pil_rows_avx2.cc
  detect/preprocess.cc
  detect/roi_align.cc
  detect/roi_stage.cc
  detect/kernels_avx2.cc
  detect/kernels_avx512.cc
  detect/kernels_portable.cc
  detect/stem_conv.cc
  detect/vector_isa.cc
  detect/winograd.cc
)
# Each instruction set's kernels in their own file, compiled for it; they run only where the CPU
# reports it (vector_isa.cc asks). -O3 in every build: the register blocks of the matrix products
# (arrays of vectors in loops of constant bounds) stay in registers only when fully unrolled,
# 3x faster than at -O2.
set_source_files_properties(detect/kernels_portable.cc PROPERTIES COMPILE_OPTIONS "-O3")
set_source_files_properties(detect/kernels_avx2.cc PROPERTIES COMPILE_OPTIONS "-O3;-mavx2;-mfma")
set_source_files_properties(detect/kernels_avx512.cc PROPERTIES COMPILE_OPTIONS "-O3;-mavx512f;-mfma")
# Without FMA: PIL's resampling rounds every multiply and add on its own (bit-exact with it).
set_source_files_properties(detect/pil_rows_avx2.cc PROPERTIES COMPILE_OPTIONS "-O3;-mavx2;-ffp-contract=off")
target_include_directories(monolss_detect PUBLIC ${MONOLSS_PUBLIC_INCLUDES} PRIVATE ${DNNL_INCLUDE_DIR})
target_link_libraries(monolss_detect PUBLIC monolss_core
                      PRIVATE monolss_torchio ${DNNL_LIBRARY} OpenMP::OpenMP_CXX opencv_imgproc opencv_calib3d)

add_library(monolss_train_data
  train/data/augment.cc
  train/data/batch_loader.cc
  train/data/htl.cc
  train/data/lr_schedule.cc
  train/data/target_drawing.cc
  train/data/train_config.cc
  train/data/train_frame.cc
  train/data/train_targets.cc
)
target_include_directories(monolss_train_data PUBLIC ${MONOLSS_PUBLIC_INCLUDES})
target_link_libraries(monolss_train_data PUBLIC monolss_core monolss_detect PRIVATE yaml-cpp)

if(MONOLSS_WITH_TORCH)
  # Torch headers stay in these files; nothing outside nn/train includes them.
  add_library(monolss_train
    train/decode.cc
    train/detect_net.cc
    train/distributed.cc
    train/dla34.cc
    train/dla_up.cc
    train/losses.cc
    train/lss.cc
    train/monolss_net.cc
    train/official_init.cc
    train/roi_align.cc
    train/state_dict.cc
    train/torch_tensors.cc
    train/train_batch.cc
    train/train_checkpoint.cc
    train/trainer.cc
  )
  target_include_directories(monolss_train PUBLIC ${MONOLSS_PUBLIC_INCLUDES})
  target_link_libraries(monolss_train PUBLIC monolss_train_data monolss_detect monolss_torchio monolss_eval torch)
  # c10d's Gloo process group (compiled into Debian's LibTorch) needs its flag and Gloo's headers.
  set_source_files_properties(train/distributed.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO
                              SKIP_UNITY_BUILD_INCLUSION ON)
  # torch/torch.h is most of each file's ~30 s compile: the files compiled in groups of five parse
  # it three times instead of fifteen (a cold build, as CI's, is ~4 min shorter on 2 cores).
  set_target_properties(monolss_train PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
  # The rest of the parse is done once: every torch-linked target (this one, monolss-train, the
  # torch tests and benches) includes this precompiled torch/torch.h (a 43 s parse, 11 s from it).
  target_precompile_headers(monolss_train PRIVATE <torch/torch.h>)
  # (No monolss_train_EXPORTS: a macro the header was built with must be defined where it is used.)
  set_target_properties(monolss_train PROPERTIES DEFINE_SYMBOL "")
endif()

# A torch-linked target of another directory reuses that precompiled header. GCC takes it only
# from code compiled like the library's, so a program's files are compiled position-independent
# (-fPIC, not the default -fpie: the same machine code in a PIE program).
function(monolss_use_torch_pch target)
  target_precompile_headers(${target} REUSE_FROM monolss_train)
  if(BUILD_SHARED_LIBS)
    target_compile_options(${target} PRIVATE -fPIC)
  endif()
endfunction()
