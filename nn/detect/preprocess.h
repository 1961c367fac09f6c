// The official test-time preprocessing, reproduced bit for bit: the CenterNet affine (image
// centre to the centre of a 1280x384 input, uniform scale 1280 / crop width) computed with
// OpenCV's getAffineTransform exactly as the official code does, then resampled like PIL's
// Image.transform(AFFINE, BILINEAR) (Pillow's Geometry.c: output pixel centres at +0.5, samples
// outside the source are 0, bilinear in double with edge clipping, truncation to uint8), then
// /255 and ImageNet mean/std in float32, HWC to CHW. Torch-free; rows in parallel on the calling
// thread's OpenMP threads.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

namespace monolss::detect {

inline constexpr int kInputWidth = 1280, kInputHeight = 384;

struct Preprocessed {
  cv::Mat rgb_u8;                        // kInputHeight x kInputWidth, CV_8UC3, RGB
  std::vector<float> chw;                // 3 x kInputHeight x kInputWidth, normalised
  std::array<float, 4> coord_range{};    // x0, y0, x1, y1: the crop in image pixels
  double ratio_x = 0, ratio_y = 0;       // image size / output grid size (320 x 96)
};

// The output-to-input affine map of the official code (a 2x3 row-major matrix), for an image of
// the given size, crop centre and crop size.
std::array<double, 6> InverseAffine(double centre_x, double centre_y, double crop_width,
                                    int out_width = kInputWidth, int out_height = kInputHeight);

// The image-to-input map of the same affine (what the official code applies to label boxes).
std::array<double, 6> ForwardAffine(double centre_x, double centre_y, double crop_width,
                                    int out_width = kInputWidth, int out_height = kInputHeight);

// PIL's Image.transform((w, h), AFFINE, data, BILINEAR) of an 8-bit RGB (or any 3-channel)
// image. `vectors`: with AVX2 where the CPU has it (the same bytes; false: scalar, for tests).
cv::Mat PilAffineBilinear(const cv::Mat& image, const std::array<double, 6>& data, int out_width,
                          int out_height, bool vectors = true);

// PIL's bilinear sampling at the source positions of a CV_32FC2 map (pixel-edge coordinates, as
// InputSampleMap gives them): an output pixel samples the source as PilAffineBilinear would
// (`vectors` as there).
cv::Mat PilRemapBilinear(const cv::Mat& image, const cv::Mat& sample_map, bool vectors = true);

// `rgb` (8-bit RGB) through the affine that maps the crop of the given centre and size onto the
// input (training: the crop of the augmentation).
Preprocessed PreprocessCrop(const cv::Mat& rgb, double centre_x, double centre_y, double crop_width,
                            double crop_height, int out_width, int out_height);

// `rgb` is the decoded image in RGB order (8-bit, 3 channels), at test time: the whole image is
// the crop. The input size must be a multiple of 32 (the official model: 1280 x 384); the
// network's output grid is a quarter of it.
Preprocessed PreprocessForTest(const cv::Mat& rgb, int out_width = kInputWidth,
                               int out_height = kInputHeight);

struct CameraView;
// The network input of an image seen through a camera view (camera_view.h), in one bilinear
// pass: the official test preprocessing when the view is official, else PIL's bilinear sampling
// through the composed map (an affine, or with lens distortion `sample_map` from
// InputSampleMap, computed when empty). coord_range and the ratios are those of the view.
Preprocessed PreprocessView(const cv::Mat& rgb, const CameraView& view, int out_width, int out_height,
                            const cv::Mat& sample_map = cv::Mat());

// An 8-bit 3-channel image with its first and third channels swapped (BGR to RGB and back),
// rows in parallel on the calling thread's OpenMP threads. Not cv::cvtColor: OpenCV's own
// thread pool (TBB in Debian's build) then keeps its workers on the cores that the dense
// graph's OpenMP threads need next (8-10 ms more per image measured on 2 cores).
cv::Mat SwapRedBlue(const cv::Mat& image);

// Float normalisation of an RGB uint8 input: ((u8 / 255) - mean) / std per channel, CHW.
std::vector<float> NormaliseImageNet(const cv::Mat& rgb_u8);

}  // namespace monolss::detect
