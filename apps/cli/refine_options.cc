#include "apps/cli/refine_options.h"

#include <stdexcept>

#include "apps/cli/option_checks.h"
#include "monolss/core/error.h"

namespace monolss::apps {

pipeline::RefinementOptions RefineCommandOptions::Refinement() const {
  pipeline::RefinementOptions o = refinement;
  o.settings.use_depth_samples = !no_depth_samples;
  for (const std::string& item : sigmas) {
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw Error("--sigma: expected TERM=VALUE, got '" + item + "'");
    double value = 0;
    try {
      size_t used = 0;
      value = std::stod(item.substr(eq + 1), &used);
      if (used != item.size() - eq - 1) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw Error("--sigma: '" + item.substr(eq + 1) + "' is not a number");
    }
    o.settings.sigmas.emplace_back(item.substr(0, eq), value);
  }
  return o;
}

void AddRefineOptions(CLI::App* command, RefineCommandOptions* options) {
  pipeline::RefineFiles* files = &options->refinement.files;
  pipeline::RefineSettings* settings = &options->refinement.settings;
  command->add_option("--kitti-root", files->kitti_root,
                      "KITTI root (calibrations, image sizes); without it, --det-dir is `monolss detect`'s output "
                      "for one's own images or video (its camera.txt and image_sizes.txt)")
      ->check(CLI::ExistingDirectory);
  command->add_option("--split", files->split, "Split: a name in ROOT/ImageSets or a path (with --kitti-root)");
  command->add_option("--det-dir", files->det_dir, "Detections to refine (<id>.txt, KITTI format)")
      ->required()
      ->check(CLI::ExistingDirectory);
  command->add_option("--sidecar-dir", files->sidecar_dir,
                      "Directory of <id>.json sidecars (default: beside the .txt files)")
      ->check(CLI::ExistingDirectory);
  command->add_option("--image-sizes", files->image_sizes,
                      "'id width height' lines, for frames without images (default: "
                      "ROOT/training/image_sizes.txt when present)")
      ->check(CLI::ExistingFile);
  command->add_option("--threads", settings->threads, "Images refined in parallel (0: one per core)")
      ->check(AtLeast(0))
      ->capture_default_str();
  command->add_flag("--sequence", settings->sequence,
                    "Solve each recording (frames with the same calibration: a video) as one problem with "
                    "one shared ground plane");
  command->add_option("--window", settings->window,
                      "With --sequence: one ground plane per window of this many consecutive frames of a "
                      "recording (0: one for the whole recording; default: 30 for one's own video or images, "
                      "0 for a KITTI root, whose recordings are days, not drives; docs/cameras.md)")
      ->check(AtLeast(0));
  command->add_option("--enable", settings->enable,
                      "Terms to switch on (overlap is off by default): box2d, centre, depth, "
                      "dims, yaw, ground, overlap")
      ->delimiter(',');
  command->add_option("--disable", settings->disable, "Terms to switch off (after --enable)")
      ->delimiter(',');
  command->add_option("--sigma", options->sigmas, "Term sigmas, e.g. ground=0.3,box2d=6")
      ->delimiter(',');
  command->add_option("--loss", settings->loss, "Robust loss on data terms: huber, cauchy, none")
      ->capture_default_str();
  command->add_option("--loss-scale", settings->loss_scale, "Robust loss scale, in sigmas")
      ->capture_default_str()
      ->check(Positive());
  command->add_option("--max-iterations", settings->max_iterations,
                      "Solver iterations (default: 100 per image, 1000 with --sequence, whose problems are larger)")
      ->check(InRange(1, 100000));
  command->add_option("--depth-sigma-scale", settings->depth_sigma_scale,
                      "Scale of the depth model's sigma for detections without their own (the "
                      "model is a monocular detector's; use ~0.1 for LiDAR-accurate boxes)")
      ->check(Positive());
  command->add_flag("--no-depth-samples", options->no_depth_samples,
                    "Ignore the sidecars' 49 depth samples (one Gaussian per object)");
  command->add_flag("--overwrite", options->refinement.overwrite,
                    "Write into output directories even when they hold files this command did not "
                    "write (those are kept; files of the same name are replaced); for refine-eval, also "
                    "replace a --json file that is not an earlier output of it");
}

}  // namespace monolss::apps
