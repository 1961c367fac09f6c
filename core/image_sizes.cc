#include "monolss/core/image_sizes.h"

#include <filesystem>

#include "monolss/core/error.h"
#include "monolss/core/image_io.h"
#include "monolss/core/kitti_root.h"
#include "monolss/core/text_fields.h"

namespace monolss {

ImageSizes ReadImageSizes(const std::string& path) {
  ImageSizes sizes;
  const std::string text = ReadTextFile(path);
  const std::vector<std::string_view> lines = SplitLines(text);
  for (size_t n = 0; n < lines.size(); ++n) {
    if (IsBlank(lines[n])) continue;
    const TextLocation where{path, static_cast<int>(n + 1)};
    const std::vector<std::string_view> f = SplitFields(lines[n]);
    if (f.size() != 3) ThrowLineError(where, "expected 'id width height'");
    const int width = ParseIntegral(f[1], where, "width"), height = ParseIntegral(f[2], where, "height");
    if (width <= 0 || height <= 0 || width > 100000 || height > 100000) {
      ThrowLineError(where, "image size must be 1..100000 pixels each way");
    }
    const auto [it, inserted] = sizes.insert({std::string(f[0]), {width, height}});
    if (!inserted && it->second != std::make_pair(width, height)) {
      ThrowFieldError(where, "id", f[0],
                      "appears twice with different sizes (" + std::to_string(it->second.first) + "x" +
                          std::to_string(it->second.second) + " earlier)");
    }
  }
  return sizes;
}

std::string FormatImageSizes(const std::vector<std::pair<std::string, ImageSize>>& frames) {
  std::string text;
  for (const auto& [id, size] : frames) {
    text += id + " " + std::to_string(size.first) + " " + std::to_string(size.second) + "\n";
  }
  return text;
}

ImageSize FrameSize(const KittiRoot* root, const std::string& id, const ImageSizes& sizes,
                    const std::string& sizes_file) {
  if (root && std::filesystem::exists(root->ImagePath(id))) return ReadImageSize(root->ImagePath(id));
  if (const auto it = sizes.find(id); it != sizes.end()) return it->second;
  throw Error("frame " + id + ": no image and no entry in " +
              (sizes_file.empty() ? std::string("an --image-sizes file") : sizes_file));
}

}  // namespace monolss
