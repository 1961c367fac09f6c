#include "monolss/nn/detect/preprocess.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "monolss/core/error.h"
#include "monolss/nn/detect/camera_view.h"
#include "monolss/nn/detect/internal/pil_rows.h"
#include "monolss/nn/detect/internal/vector_isa.h"

namespace monolss::detect {

namespace {

// The official get_affine_transform(center, crop, rot 0, (W, H)): three float32 point pairs
// (centre, a point half a crop width above it, and the third point of a right angle), solved
// with OpenCV's getAffineTransform as the official code does.
std::array<double, 6> CenterNetAffine(double centre_x, double centre_y, double crop_width,
                                      int out_width, int out_height, bool inverse) {
  const auto third = [](const cv::Point2f& a, const cv::Point2f& b) {
    const cv::Point2f d = a - b;
    return cv::Point2f(b.x - d.y, b.y + d.x);
  };
  cv::Point2f src[3], dst[3];
  src[0] = cv::Point2f(static_cast<float>(centre_x), static_cast<float>(centre_y));
  src[1] = cv::Point2f(static_cast<float>(centre_x + 0.0),
                       static_cast<float>(centre_y + crop_width * -0.5));
  dst[0] = cv::Point2f(static_cast<float>(out_width * 0.5), static_cast<float>(out_height * 0.5));
  dst[1] = cv::Point2f(static_cast<float>(out_width * 0.5),
                       static_cast<float>(out_height * 0.5 + out_width * -0.5));
  src[2] = third(src[0], src[1]);
  dst[2] = third(dst[0], dst[1]);
  const cv::Mat m = inverse ? cv::getAffineTransform(dst, src) : cv::getAffineTransform(src, dst);
  std::array<double, 6> a;
  for (int i = 0; i < 6; ++i) a[i] = m.at<double>(i / 3, i % 3);
  return a;
}

}  // namespace

std::array<double, 6> InverseAffine(double centre_x, double centre_y, double crop_width,
                                    int out_width, int out_height) {
  return CenterNetAffine(centre_x, centre_y, crop_width, out_width, out_height, true);
}

std::array<double, 6> ForwardAffine(double centre_x, double centre_y, double crop_width,
                                    int out_width, int out_height) {
  return CenterNetAffine(centre_x, centre_y, crop_width, out_width, out_height, false);
}

namespace {

// One output pixel of PIL's bilinear transform, sampling the source at (xin, yin) in pixel-edge
// coordinates (Pillow's Geometry.c): 0 outside, edge clipping, double arithmetic, truncation.
inline void PilSample(const cv::Mat& image, double xin, double yin, cv::Vec3b* dst) {
  const int xsize = image.cols, ysize = image.rows;
  if (xin < 0.0 || xin >= xsize || yin < 0.0 || yin >= ysize) return;  // stays 0
  const auto xclip = [&](int x) { return x < 0 ? 0 : (x < xsize ? x : xsize - 1); };
  const auto yclip = [&](int y) { return y < 0 ? 0 : (y < ysize ? y : ysize - 1); };
  const auto floor_int = [](double v) { return v < 0.0 ? static_cast<int>(std::floor(v)) : static_cast<int>(v); };
  xin -= 0.5;
  yin -= 0.5;
  const int xi = floor_int(xin), yi = floor_int(yin);
  const double dx = xin - xi, dy = yin - yi;
  const int x0 = xclip(xi), x1 = xclip(xi + 1);
  const cv::Vec3b* row0 = image.ptr<cv::Vec3b>(yclip(yi));
  const bool has_row1 = yi + 1 >= 0 && yi + 1 < ysize;
  const cv::Vec3b* row1 = has_row1 ? image.ptr<cv::Vec3b>(yi + 1) : nullptr;
  for (int b = 0; b < 3; ++b) {
    double v1 = row0[x0][b] + (row0[x1][b] - static_cast<double>(row0[x0][b])) * dx;
    if (has_row1) {
      const double v2 = row1[x0][b] + (row1[x1][b] - static_cast<double>(row1[x0][b])) * dx;
      v1 = v1 + (v2 - v1) * dy;
    }
    (*dst)[b] = static_cast<uchar>(v1);
  }
}

PilSource SourceOf(const cv::Mat& image) {
  return {image.data, static_cast<int64_t>(image.step), image.cols, image.rows};
}

// Whether the AVX2 rows (pil_rows.h) sample `image`: on a CPU with AVX2, of 2 columns or more
// and byte offsets within 32 bits.
bool VectorsSample(const cv::Mat& image) {
  return CpuRuns(VectorIsa::kAvx2) && image.cols >= 2 &&
         static_cast<double>(image.rows) * static_cast<double>(image.step) < 2147483648.0;
}

}  // namespace

cv::Mat PilAffineBilinear(const cv::Mat& image, const std::array<double, 6>& a, int out_width, int out_height,
                          bool vectors) {
  if (image.type() != CV_8UC3) throw Error("PIL affine: expected an 8-bit 3-channel image");
  cv::Mat out(out_height, out_width, CV_8UC3, cv::Scalar(0, 0, 0));
  // Four pixels at a time with AVX2 where the CPU has it, the rows' first multiple of 4 (a KITTI
  // image to 1280 x 384 on 2 threads of a Zen 5: 1.56 against 2.75 ms).
  const PilSource source = SourceOf(image);
  const int vector_width = vectors && VectorsSample(image) ? out_width / 4 * 4 : 0;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < out_height; ++y) {
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(y);
    if (vector_width > 0) PilAffineRowAvx2(source, a.data(), y, vector_width, out.ptr<uint8_t>(y));
    for (int x = vector_width; x < out_width; ++x) {
      const double xo = x + 0.5, yo = y + 0.5;
      PilSample(image, a[0] * xo + a[1] * yo + a[2], a[3] * xo + a[4] * yo + a[5], &dst[x]);
    }
  }
  return out;
}

cv::Mat PilRemapBilinear(const cv::Mat& image, const cv::Mat& sample_map, bool vectors) {
  if (image.type() != CV_8UC3) throw Error("PIL remap: expected an 8-bit 3-channel image");
  if (sample_map.type() != CV_32FC2) throw Error("PIL remap: expected a CV_32FC2 map");
  cv::Mat out(sample_map.rows, sample_map.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  // As PilAffineBilinear (the same map of a KITTI image: 1.47 against 2.42 ms).
  const PilSource source = SourceOf(image);
  const int vector_width = vectors && VectorsSample(image) ? out.cols / 4 * 4 : 0;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < out.rows; ++y) {
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(y);
    const cv::Vec2f* at = sample_map.ptr<cv::Vec2f>(y);
    if (vector_width > 0) PilMapRowAvx2(source, sample_map.ptr<float>(y), vector_width, out.ptr<uint8_t>(y));
    for (int x = vector_width; x < out.cols; ++x) PilSample(image, at[x][0], at[x][1], &dst[x]);
  }
  return out;
}

cv::Mat SwapRedBlue(const cv::Mat& image) {
  if (image.type() != CV_8UC3) throw Error("SwapRedBlue: expected an 8-bit 3-channel image");
  cv::Mat out(image.rows, image.cols, CV_8UC3);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < image.rows; ++y) {
    const cv::Vec3b* from = image.ptr<cv::Vec3b>(y);
    cv::Vec3b* to = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < image.cols; ++x) to[x] = cv::Vec3b(from[x][2], from[x][1], from[x][0]);
  }
  return out;
}

std::vector<float> NormaliseImageNet(const cv::Mat& rgb_u8) {
  static const float kMean[3] = {0.485f, 0.456f, 0.406f}, kStd[3] = {0.229f, 0.224f, 0.225f};
  // Each of the 256 values of each channel once, by the same float expression (bit-exact with
  // computing it per pixel; measured 2.1 against 3.9 ms for 1280x384 on 2 threads).
  float table[3][256];
  for (int c = 0; c < 3; ++c) {
    for (int v = 0; v < 256; ++v) table[c][v] = (static_cast<float>(v) / 255.0f - kMean[c]) / kStd[c];
  }
  const int h = rgb_u8.rows, w = rgb_u8.cols;
  std::vector<float> chw(3 * static_cast<size_t>(h) * w);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < h; ++y) {
    const cv::Vec3b* row = rgb_u8.ptr<cv::Vec3b>(y);
    for (int c = 0; c < 3; ++c) {
      float* out = chw.data() + (static_cast<size_t>(c) * h + y) * w;
      for (int x = 0; x < w; ++x) out[x] = table[c][row[x][c]];
    }
  }
  return chw;
}

Preprocessed PreprocessCrop(const cv::Mat& rgb, double cx, double cy, double crop_w, double crop_h,
                            int out_width, int out_height) {
  if (rgb.empty() || rgb.type() != CV_8UC3) throw Error("preprocess: expected an 8-bit RGB image");
  Preprocessed p;
  p.rgb_u8 = PilAffineBilinear(rgb, InverseAffine(cx, cy, crop_w, out_width, out_height),
                               out_width, out_height);
  p.chw = NormaliseImageNet(p.rgb_u8);
  p.coord_range = {static_cast<float>(cx - crop_w / 2), static_cast<float>(cy - crop_h / 2),
                   static_cast<float>(cx + crop_w / 2), static_cast<float>(cy + crop_h / 2)};
  p.ratio_x = rgb.cols / (out_width / 4.0);
  p.ratio_y = rgb.rows / (out_height / 4.0);
  return p;
}

Preprocessed PreprocessForTest(const cv::Mat& rgb, int out_width, int out_height) {
  return PreprocessCrop(rgb, rgb.cols / 2.0, rgb.rows / 2.0, rgb.cols, rgb.rows, out_width, out_height);
}

Preprocessed PreprocessView(const cv::Mat& rgb, const CameraView& view, int out_width, int out_height,
                            const cv::Mat& sample_map) {
  if (view.IsOfficial()) return PreprocessForTest(rgb, out_width, out_height);
  if (rgb.empty() || rgb.type() != CV_8UC3) throw Error("preprocess: expected an 8-bit RGB image");
  Preprocessed p;
  if (view.user.HasDistortion()) {
    p.rgb_u8 = PilRemapBilinear(rgb, sample_map.empty() ? InputSampleMap(view, out_width, out_height) : sample_map);
  } else {
    p.rgb_u8 = PilAffineBilinear(rgb, InputToUserAffine(view, out_width, out_height), out_width, out_height);
  }
  p.chw = NormaliseImageNet(p.rgb_u8);
  // Decoding works in the view, as on an image of the view's size.
  p.coord_range = {0, 0, static_cast<float>(view.view_width), static_cast<float>(view.view_height)};
  p.ratio_x = view.view_width / (out_width / 4.0);
  p.ratio_y = view.view_height / (out_height / 4.0);
  return p;
}

}  // namespace monolss::detect
