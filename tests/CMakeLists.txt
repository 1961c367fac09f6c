find_package(GTest REQUIRED)
include(GoogleTest)

# Test code that only drives the libraries does no arithmetic worth optimising: at -O1 (release)
# it compiles in 70 % of the -O3 time, and at -O0 (sanitizers) in 45 % of the -O1 time. The code
# under test keeps its build's flags. (Not the nn tests: they compute reference convolutions and
# tensors themselves, and took twice as long unoptimised.)
function(monolss_quick_compile target)
  if(MONOLSS_SANITIZE)
    target_compile_options(${target} PRIVATE -O0)
  else()
    target_compile_options(${target} PRIVATE -O1)
  endif()
endfunction()

# Tests that read ../shared find it through MONOLSS_SHARED_DIR (the default is the directory
# beside the repository); they skip, saying so, when it is absent, and ctest counts them as skipped.
get_filename_component(MONOLSS_DEFAULT_SHARED "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
set(MONOLSS_SHARED_DIR "${MONOLSS_DEFAULT_SHARED}" CACHE PATH "The shared data directory")

add_executable(monolss_core_tests
  core/bounded_files_test.cc
  core/box3d_test.cc
  core/calibration_test.cc
  core/camera_test.cc
  core/detection_test.cc
  core/evaluator_test.cc
  core/evaluator_kitti_test.cc
  core/image_io_test.cc
  core/iou_test.cc
  core/kitti_label_test.cc
  core/output_file_test.cc
  core/output_set_test.cc
  core/run_paths_test.cc
  core/line_plot_test.cc
  core/split_test.cc
  core/submission_test.cc
  core/synth_test.cc
  core/test_support.cc
)
target_include_directories(monolss_core_tests PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_core_tests PRIVATE monolss_core monolss_eval monolss_synth GTest::gtest_main nlohmann_json::nlohmann_json PkgConfig::LIBZIP opencv_imgcodecs)
target_compile_definitions(monolss_core_tests PRIVATE MONOLSS_SHARED_DIR="${MONOLSS_SHARED_DIR}")
monolss_quick_compile(monolss_core_tests)
gtest_discover_tests(monolss_core_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

add_executable(monolss_cli_tests apps/cli_test.cc apps/submit_cli_test.cc apps/hostile_inputs_test.cc apps/hostile_world.cc apps/interrupt_test.cc
  apps/video_cli_test.cc
  apps/cli_support.cc core/test_support.cc)
target_link_libraries(monolss_cli_tests PRIVATE PkgConfig::LIBZIP)
if(MONOLSS_WITH_TORCH)
  target_sources(monolss_cli_tests PRIVATE apps/train_cli_test.cc)
  target_link_libraries(monolss_cli_tests PRIVATE monolss_torchio)
endif()
target_include_directories(monolss_cli_tests PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_cli_tests PRIVATE monolss_core GTest::gtest_main nlohmann_json::nlohmann_json
                      opencv_videoio opencv_imgcodecs)  # the tests make and read videos themselves
target_compile_definitions(monolss_cli_tests PRIVATE
  MONOLSS_SHARED_DIR="${MONOLSS_SHARED_DIR}"
  MONOLSS_BINARY="$<TARGET_FILE:monolss>")
add_dependencies(monolss_cli_tests monolss)
monolss_quick_compile(monolss_cli_tests)
gtest_discover_tests(monolss_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# Everything of nn that needs no LibTorch (so the sanitizer build runs it): torch.save files,
# the inference engine against the official tensors, and training's torch-free half.
add_executable(monolss_nn_tests
  nn/camera_view_test.cc
  nn/detect_parity_test.cc
  nn/detector_test.cc
  nn/fixture_tensors.cc
  nn/hostile_checkpoint_test.cc
  nn/isa.cc
  nn/near_ties.cc
  nn/preprocess_test.cc
  nn/aligned_vector_test.cc
  nn/stem_conv_test.cc
  nn/torch_file_test.cc
  nn/training_parts_test.cc
  nn/winograd_test.cc
  nn/augment_test.cc
  core/test_support.cc
)
target_include_directories(monolss_nn_tests PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_include_directories(monolss_nn_tests PRIVATE ${DNNL_INCLUDE_DIR})
target_link_libraries(monolss_nn_tests PRIVATE monolss_torchio monolss_detect monolss_train_data monolss_synth
                      ${DNNL_LIBRARY} PkgConfig::LIBZIP OpenMP::OpenMP_CXX opencv_imgcodecs opencv_calib3d GTest::gtest_main)
target_compile_definitions(monolss_nn_tests PRIVATE MONOLSS_SHARED_DIR="${MONOLSS_SHARED_DIR}")
gtest_discover_tests(monolss_nn_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# The parity tests once more under lower instruction sets than the machine's: oneDNN and ATen
# then take the blockings and reduction orders of an AVX2 (or AVX, SSE4.1) CPU, so that an
# AVX-512 machine also checks the paths that most users' CPUs run, and an AVX2 machine the older
# ones. Each variant is a ctest test named <suite>.<test>@<isa>, labelled parity-isa. (One variable
# per property: gtest_discover_tests splits a property's value at semicolons.) AVX2 runs
# `all`; AVX and SSE4.1, where every test is 2-3x slower, run the `cheap` forward parity only.
# A variant at or above the CPU's own instruction set skips, saying so (tests/nn/isa.cc): on an
# AVX2 machine @avx2 would repeat the run without a cap.
function(monolss_parity_isa_variants target all cheap)
  foreach(variant "avx2;AVX2;avx2;all" "avx;AVX;default;cheap" "sse41;SSE41;default;cheap")
    list(GET variant 0 suffix)
    list(GET variant 1 onednn)
    list(GET variant 2 aten)
    list(GET variant 3 which)
    gtest_discover_tests(${target} TEST_FILTER "${${which}}" TEST_SUFFIX "@${suffix}" DISCOVERY_TIMEOUT 120
      PROPERTIES TIMEOUT 900 LABELS parity-isa SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]|not below this CPU"
                 ENVIRONMENT "ONEDNN_MAX_CPU_ISA=${onednn}" ENVIRONMENT_MODIFICATION "ATEN_CPU_CAPABILITY=set:${aten}")
  endforeach()
endfunction()
if(NOT MONOLSS_SANITIZE)  # the instruction sets' numerics, not memory errors: the release run
  # (Not the per-layer timing at load: it measures this CPU, whatever oneDNN is capped to.)
  monolss_parity_isa_variants(monolss_nn_tests
    "EngineParity.*:RoiAlign.*:Convolutions/DetectorAlgorithms.*-EngineParity.LayersTimedAtLoadGiveTheOfficialHeatmap"
    "EngineParity.*:RoiAlign.*-EngineParity.LayersTimedAtLoadGiveTheOfficialHeatmap")
endif()

if(MONOLSS_WITH_TORCH)
  # One binary for everything torch-linked (the LibTorch network, training): each LibTorch
  # process takes ~1 s to start.
  add_executable(monolss_train_tests nn/network_parity_test.cc nn/train_parity_test.cc nn/trainer_test.cc
                 nn/isa.cc nn/near_ties.cc core/test_support.cc)
  target_include_directories(monolss_train_tests PRIVATE ${MONOLSS_INCLUDE_ROOT} ${DNNL_INCLUDE_DIR})
  target_link_libraries(monolss_train_tests PRIVATE monolss_train ${DNNL_LIBRARY} opencv_imgcodecs GTest::gtest_main)
  target_compile_definitions(monolss_train_tests PRIVATE MONOLSS_SHARED_DIR="${MONOLSS_SHARED_DIR}")
  monolss_use_torch_pch(monolss_train_tests)
  gtest_discover_tests(monolss_train_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  monolss_parity_isa_variants(monolss_train_tests
    "NetworkParity.*:TrainParity.*:LssUnitCase.*:RoiAlign.*-NetworkParity.SavedCheckpointsLoadBackIdentically"
    "NetworkParity.*:LssUnitCase.*:RoiAlign.*-NetworkParity.SavedCheckpointsLoadBackIdentically")
endif()

add_executable(monolss_geometry_tests
  geometry/object_priors_test.cc
  geometry/refine_costs_test.cc
  geometry/refiner_test.cc
  core/test_support.cc
)
target_include_directories(monolss_geometry_tests PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_geometry_tests PRIVATE monolss_geometry monolss_synth Ceres::ceres GTest::gtest_main)
target_compile_definitions(monolss_geometry_tests PRIVATE MONOLSS_SHARED_DIR="${MONOLSS_SHARED_DIR}")
monolss_quick_compile(monolss_geometry_tests)
gtest_discover_tests(monolss_geometry_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# The pipelines under the command and Python, on their own.
add_executable(monolss_pipeline_tests apps/pipeline_test.cc core/test_support.cc)
target_include_directories(monolss_pipeline_tests PRIVATE ${MONOLSS_INCLUDE_ROOT})
target_link_libraries(monolss_pipeline_tests PRIVATE monolss_pipeline opencv_imgcodecs GTest::gtest_main)
target_compile_definitions(monolss_pipeline_tests PRIVATE MONOLSS_SHARED_DIR="${MONOLSS_SHARED_DIR}")
monolss_quick_compile(monolss_pipeline_tests)
gtest_discover_tests(monolss_pipeline_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# Every public header compiles on its own, included the way a user of the installed package
# includes it ("monolss/core/...", nothing before it): a header that forgets an include breaks
# the build here, not in someone else's project. (Not again in the sanitizer build.)
if(NOT MONOLSS_SANITIZE)
  set(header_checks)
  foreach(header IN LISTS MONOLSS_PUBLIC_HEADERS)
    string(MAKE_C_IDENTIFIER ${header} name)
    set(source ${CMAKE_CURRENT_BINARY_DIR}/header_checks/${name}.cc)
    file(CONFIGURE OUTPUT ${source} CONTENT "#include \"monolss/${header}\"\n")
    list(APPEND header_checks ${source})
  endforeach()
  add_library(monolss_header_checks OBJECT ${header_checks})
  monolss_quick_compile(monolss_header_checks)
  target_link_libraries(monolss_header_checks PRIVATE monolss_core monolss_eval monolss_synth monolss_geometry
                        monolss_torchio monolss_detect monolss_train_data)
  if(MONOLSS_WITH_TORCH)
    target_link_libraries(monolss_header_checks PRIVATE monolss_train)
  endif()
endif()

# The Python module's tests (pytest), against the command and the shared data.
# One ctest test per file (Python.<file>), so that ctest -j runs them side by side.
if(TARGET _monolss)
  file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/python/test_*.py)
  foreach(test_file IN LISTS python_tests)
    get_filename_component(name ${test_file} NAME_WE)
    add_test(NAME Python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 900 ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MONOLSS_BINARY=$<TARGET_FILE:monolss>;MONOLSS_SHARED_DIR=${MONOLSS_SHARED_DIR}")
  endforeach()
endif()
