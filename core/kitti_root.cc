#include "monolss/core/kitti_root.h"

#include <algorithm>
#include <filesystem>

#include "monolss/core/error.h"
#include "monolss/core/split.h"
#include "monolss/core/text_fields.h"

namespace fs = std::filesystem;

namespace monolss {

KittiRoot::KittiRoot(std::string root) : root_(std::move(root)) {
  if (!fs::is_directory(root_)) throw Error(root_ + ": KITTI root is not a directory");
}

std::string KittiRoot::PartDir(KittiPart part) const {
  return root_ + (part == KittiPart::kTraining ? "/training" : "/testing");
}
std::string KittiRoot::LabelDir(KittiPart part) const { return PartDir(part) + "/label_2"; }
std::string KittiRoot::CalibDir(KittiPart part) const { return PartDir(part) + "/calib"; }
std::string KittiRoot::ImageDir(KittiPart part) const { return PartDir(part) + "/image_2"; }
std::string KittiRoot::LabelPath(const std::string& id, KittiPart part) const {
  return LabelDir(part) + "/" + id + ".txt";
}
std::string KittiRoot::CalibPath(const std::string& id, KittiPart part) const {
  return CalibDir(part) + "/" + id + ".txt";
}
std::string KittiRoot::ImageSizesPath(KittiPart part) const { return PartDir(part) + "/" + kImageSizesFile; }
std::string KittiRoot::ImagePath(const std::string& id, KittiPart part) const {
  return ImageDir(part) + "/" + id + ".png";
}

std::string KittiRoot::SplitPath(const std::string& name_or_path) const {
  return ResolveSplitPath(name_or_path, root_);
}

std::vector<std::string> KittiRoot::ReadSplit(const std::string& name_or_path) const {
  return ReadSplitFile(SplitPath(name_or_path));
}

std::string ResolveSplitPath(const std::string& name_or_path, const std::string& kitti_root) {
  if (fs::is_regular_file(name_or_path)) return name_or_path;
  if (!kitti_root.empty() && name_or_path.find('/') == std::string::npos) {
    const std::string named = kitti_root + "/ImageSets/" + name_or_path + ".txt";
    if (fs::is_regular_file(named)) return named;
    throw Error("split '" + name_or_path + "': neither a file nor " + named);
  }
  if (fs::exists(name_or_path)) throw Error("split '" + name_or_path + "': not a regular file");
  throw Error("split '" + name_or_path + "': no such file");
}

std::vector<std::string> ListLabelIds(const std::string& dir) {
  if (!fs::is_directory(dir)) throw Error(dir + ": not a directory");
  std::vector<std::string> ids;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    const fs::path& p = entry.path();
    if (p.extension() == ".txt" && entry.is_regular_file()) ids.push_back(p.stem().string());
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace monolss
