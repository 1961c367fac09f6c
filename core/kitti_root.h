// A KITTI object root: training|testing/{image_2,label_2,calib}, ImageSets/*.txt.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "monolss/core/image_sizes.h"  // ReadImageSizes, FrameSize

namespace monolss {

enum class KittiPart { kTraining, kTesting };

class KittiRoot {
 public:
  // Throws Error when `root` is not a directory.
  explicit KittiRoot(std::string root);

  const std::string& path() const { return root_; }
  std::string PartDir(KittiPart part) const;
  std::string LabelDir(KittiPart part = KittiPart::kTraining) const;
  std::string CalibDir(KittiPart part = KittiPart::kTraining) const;
  std::string ImageDir(KittiPart part = KittiPart::kTraining) const;
  std::string LabelPath(const std::string& id, KittiPart part = KittiPart::kTraining) const;
  std::string CalibPath(const std::string& id, KittiPart part = KittiPart::kTraining) const;
  std::string ImagePath(const std::string& id, KittiPart part = KittiPart::kTraining) const;
  // PART/image_sizes.txt: the sizes of the frames whose images are absent (image_sizes.h).
  std::string ImageSizesPath(KittiPart part = KittiPart::kTraining) const;

  // A split given by name ("val" -> ROOT/ImageSets/val.txt) or by path to a split file.
  std::string SplitPath(const std::string& name_or_path) const;
  std::vector<std::string> ReadSplit(const std::string& name_or_path) const;

 private:
  std::string root_;
};

// A split given as a path to a file, or (with a root) as a name in ROOT/ImageSets.
std::string ResolveSplitPath(const std::string& name_or_path, const std::string& kitti_root = "");

// The ids of the "*.txt" files in a directory, sorted; throws Error when it is not a directory.
std::vector<std::string> ListLabelIds(const std::string& dir);

}  // namespace monolss
