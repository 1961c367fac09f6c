// monolss detect: MonoLSS detections for a KITTI split or one's own images or video, as KITTI
// result files with detection sidecars (depth sigma, 49 samples), and optional pictures (the
// pipeline of apps/pipeline/detection.h).
#include <cstdio>
#include <memory>
#include <vector>

#include "apps/cli/command.h"
#include "apps/cli/option_checks.h"
#include "apps/cli/process.h"
#include "monolss/apps/pipeline/detection.h"

namespace monolss::apps {
namespace {

struct DetectArgs {
  pipeline::DetectionOptions detection;
  std::vector<int> input_size = {pipeline::DetectionOptions().input_width, pipeline::DetectionOptions().input_height};
};

int RunDetect(const DetectArgs& args) {
  pipeline::DetectionOptions options = args.detection;
  options.input_width = args.input_size.at(0), options.input_height = args.input_size.at(1);
  const pipeline::DetectionSummary summary = pipeline::RunDetection(options, ReleaseLoadingMemory);
  std::printf("%d detections in %d frames written to %s\n", summary.detections, summary.frames, options.out.c_str());
  if (summary.damaged_frames > 0) {
    std::fprintf(stderr, "monolss: warning: %d video frame(s) FFmpeg could not decode cleanly were detected on what it "
                 "made of them (--lenient)\n", summary.damaged_frames);
  }
  return 0;
}

}  // namespace

CommandRunner SetupDetectCommand(CLI::App* command) {
  auto args = std::make_shared<DetectArgs>();
  command->footer(
      "Run MonoLSS on a KITTI split (--kitti-root, --split), or on one's own images or video (--image, "
      "--images or --video) with their camera (--calib, --intrinsics or --camera). Writes OUT/<id>.txt (KITTI results: 2-decimal geometry, 4-decimal score; every image "
      "gets a file) and OUT/<id>.json (sidecar: depth sigma, the 49 per-sample depths, sigmas "
      "and LSS selection probabilities); for one's own images also OUT/camera.txt (the boxes' camera, as a KITTI "
      "calibration) and OUT/image_sizes.txt, which `monolss refine --det-dir OUT` reads. 2D boxes are in the "
      "image's pixels (undistorted), 3D boxes in its camera's frame. The files appear when the run completes (until then they are "
      "in OUT.incomplete.PID); a rerun replaces the earlier run's set as a whole. A directory "
      "holding other files is refused unless --overwrite is given.");
  command->add_option("--weights", args->detection.weights, "An official MonoLSS checkpoint")->required();
  command->add_option("--image", args->detection.image, "One image (PNG or JPEG)");
  command->add_option("--images", args->detection.images,
                      "A folder of PNG/JPEG images (by name; other files are skipped), or a text file listing "
                      "image paths; ids are the file names");
  command->add_option("--video", args->detection.video, "A video file (FFmpeg); ids are the frame numbers, 000000, ...");
  command->add_option("--calib", args->detection.calib, "The camera as a KITTI calibration file (P2)");
  command->add_option("--intrinsics", args->detection.intrinsics, "The camera as fx,fy,cx,cy in pixels");
  command->add_option("--camera", args->detection.camera,
                      "The camera as an OpenCV or ROS camera YAML (camera_matrix, distortion_coefficients, "
                      "image_width, image_height; distortion is removed) or a KITTI calibration");
  command->add_option("--kitti-root", args->detection.kitti_root, "A KITTI root");
  command->add_option("--split", args->detection.split, "Split name in ROOT/ImageSets or a file of ids");
  command->add_option("--part", args->detection.part,
                      "training or testing (default: testing for the split 'test')");
  command->add_option("--out", args->detection.out, "Output directory")->required()->check(NotEmpty());
  command->add_option("--threshold", args->detection.threshold, "Heatmap score threshold")->capture_default_str()->check(InRange(0, 1));
  command->add_option("--threads", args->detection.threads, "Threads (0: one per core)")->check(AtLeast(0));
  command->add_option("--batch", args->detection.batch, "Images per network call")->capture_default_str()->check(InRange(1, 64));
  command->add_option("--input-size", args->input_size, "Network input W H (a model trained at another size)")
      ->expected(2)
      ->capture_default_str()
      ->check(InRange(32, 8192));
  command->add_option("--convolutions", args->detection.convolutions,
                      "How the convolutions run. auto: by a rule measured per CPU kind (on AVX2 and AVX-512 the "
                      "engine's own kernels: Winograd on the stride-1 3x3 layers and on the stride-2 ones of 32 or "
                      "more input channels, its direct kernel on the 7x7 first "
                      "layer (and on AVX-512 on the 16-channel 3x3 after it); "
                      "else oneDNN's direct ones); fastest: per layer, the faster of the engine's kernel and "
                      "oneDNN's, timed at load (a few seconds); winograd: the engine's own kernels wherever they "
                      "apply; direct: oneDNN's direct ones only")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "fastest", "winograd", "direct"}));
  command->add_option("--winograd-isa", args->detection.winograd_isa,
                      "The widest instruction set the engine's own kernels may use: avx512 (the best the CPU has), "
                      "avx2 or portable (a narrower path's results on this machine, e.g. to compare with an AVX2 "
                      "one; oneDNN's kernels follow the environment variable ONEDNN_MAX_CPU_ISA)")
      ->capture_default_str()
      ->check(CLI::IsMember({"avx512", "avx2", "portable"}));
  command->add_option("--max-image-pixels", args->detection.max_image_pixels,
                      "Refuse images larger than this many pixels, from their header (memory: 3 bytes each)")
      ->capture_default_str()
      ->check(AtLeast(1));
  command->add_option("--every", args->detection.every, "Every N-th frame of the video, folder or split")
      ->capture_default_str()
      ->check(AtLeast(1));
  command->add_flag("--lenient", args->detection.lenient,
                    "Go on past video frames FFmpeg cannot decode cleanly (detected on what it makes of them, and "
                    "counted); without it such a frame is an error");
  command->add_option("--max-frames", args->detection.max_frames, "At most this many frames (0: all)")
      ->capture_default_str()
      ->check(AtLeast(0));
  command->add_option("--virtual-camera", args->detection.virtual_camera,
                      "auto: see images whose focal length differs from the training camera's through a "
                      "virtual camera with --virtual-focal (docs/cameras.md); on: always; off: never")
      ->capture_default_str();
  command->add_option("--virtual-focal", args->detection.virtual_focal, "The training camera's focal length, pixels")
      ->default_str("721.5377")  // KITTI's P2; CLI11 would print 6 digits
      ->check(InRange(10, 1e5));
  command->add_option("--viz", args->detection.viz,
                      "Pictures: 3D boxes, bird's-eye view, LSS maps; a folder (a PNG per frame) or a video file "
                      "(.avi, .mp4, .mkv)")
      ->check(NotEmpty());
  command->add_flag("--overwrite", args->detection.overwrite,
                    "Write into --out/--viz even when they hold files monolss detect did not write "
                    "(those are kept; files of the same name are replaced)");
  return [args] { return RunDetect(*args); };
}

}  // namespace monolss::apps
