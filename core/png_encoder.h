// Fast PNG encoding for generated images: no row filters and Huffman-only deflate, about 5x
// faster than OpenCV's imencode (which tries every filter on every row) for noisy images,
// still lossless and readable by any PNG decoder.
#pragma once

#include <string>

#include <opencv2/core.hpp>

namespace monolss {

// `image` is 8-bit BGR or grey. Returns the PNG file's bytes; throws Error on failure.
std::string EncodePngFast(const cv::Mat& image);

// The same with libpng's adaptive filters and zlib's default level: small files for plots and
// pictures with flat areas.
std::string EncodePng(const cv::Mat& image);

}  // namespace monolss
