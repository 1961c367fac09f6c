// Reading and writing images with libpng and libjpeg directly. OpenCV's imgcodecs would do the
// same, but Debian's build of it loads ~130 more shared libraries (GDAL, Poppler, HDF5, ...):
// ~90 ms and ~35 MB at the start of every program that links it.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include <opencv2/core.hpp>

namespace monolss {

// An 8-bit BGR image, as cv::imread(path, IMREAD_COLOR) gives it: PNG of any colour type and
// bit depth (grey expanded, palette resolved, alpha dropped, 16 bits reduced to 8) or JPEG
// (grey or colour). Throws monolss::Error naming the file when it cannot be read.
// The default pixel budget of ReadImage: 100 megapixels (a 10000 x 10000 image, 300 MB decoded),
// far above any camera's frame; a file declaring more is refused from its header, before decoding.
inline constexpr int64_t kMaxImagePixels = 100'000'000;
cv::Mat ReadImage(const std::string& path, int64_t max_pixels = kMaxImagePixels);
// Throws Error naming `path` when width x height is over max_pixels (ReadImage's check, for
// callers that read the header first).
void CheckImagePixels(const std::string& path, int width, int height, int64_t max_pixels);

// (width, height) from the file's header alone (PNG or JPEG).
std::pair<int, int> ReadImageSize(const std::string& path);

// JPEG (libjpeg's defaults: 4:2:0, baseline) of an 8-bit BGR or grey image.
std::string EncodeJpeg(const cv::Mat& image, int quality = 95);

// PNG or JPEG by the path's extension (.png, .jpg, .jpeg), written atomically.
void WriteImage(const std::string& path, const cv::Mat& image, int jpeg_quality = 95);

}  // namespace monolss
