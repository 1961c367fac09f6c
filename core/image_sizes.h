// Image sizes without the images: ROOT/training/image_sizes.txt of a KITTI root whose images are
// absent, and the OUT/image_sizes.txt that `monolss detect` writes for one's own frames (which
// `monolss refine` reads). One `id width height` line per frame.
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace monolss {

class KittiRoot;

inline constexpr char kImageSizesFile[] = "image_sizes.txt";

using ImageSize = std::pair<int, int>;  // width, height
using ImageSizes = std::map<std::string, ImageSize>;

// Throws Error naming file, line and field (sizes 1..100000, one size per id).
ImageSizes ReadImageSizes(const std::string& path);

// The file's text, one line per frame in the order given.
std::string FormatImageSizes(const std::vector<std::pair<std::string, ImageSize>>& frames);

// A frame's image size, in one order everywhere: the header of its image when `root` (may be
// null) has the image, else its line in `sizes`, which was read from `sizes_file` (empty: none).
// Throws Error naming the frame and where its size was looked for.
ImageSize FrameSize(const KittiRoot* root, const std::string& id, const ImageSizes& sizes,
                    const std::string& sizes_file);

}  // namespace monolss
