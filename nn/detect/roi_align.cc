#include "monolss/nn/detect/roi_align.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace monolss::detect {
namespace {

// One bilinear sample: four neighbours and their weights (all zero outside the map).
template <typename T>
struct Sample {
  int64_t p1 = 0, p2 = 0, p3 = 0, p4 = 0;
  T w1 = 0, w2 = 0, w3 = 0, w4 = 0;
};

template <typename T>
Sample<T> Bilinear(int64_t height, int64_t width, T y, T x) {
  Sample<T> s;
  if (!std::isfinite(y) || !std::isfinite(x)) return s;  // a degenerate box samples nothing
  if (y < -1.0 || y > height || x < -1.0 || x > width) return s;
  if (y <= 0) y = 0;
  if (x <= 0) x = 0;
  int64_t y_low = static_cast<int64_t>(y), x_low = static_cast<int64_t>(x), y_high, x_high;
  if (y_low >= height - 1) {
    y_high = y_low = height - 1;
    y = static_cast<T>(y_low);
  } else {
    y_high = y_low + 1;
  }
  if (x_low >= width - 1) {
    x_high = x_low = width - 1;
    x = static_cast<T>(x_low);
  } else {
    x_high = x_low + 1;
  }
  const T ly = y - y_low, lx = x - x_low, hy = 1. - ly, hx = 1. - lx;
  s.p1 = y_low * width + x_low;
  s.p2 = y_low * width + x_high;
  s.p3 = y_high * width + x_low;
  s.p4 = y_high * width + x_high;
  s.w1 = hy * hx;
  s.w2 = hy * lx;
  s.w3 = ly * hx;
  s.w4 = ly * lx;
  return s;
}

// The sampling grid of one RoI: for each output bin, its bilinear samples, and the divisor.
template <typename T>
struct RoiGrid {
  std::vector<Sample<T>> samples;  // bins * per_bin, bin-major
  int per_bin = 1;
  T count = 1;
};

template <typename T>
RoiGrid<T> MakeGrid(const T* box, int64_t height, int64_t width, int output) {
  const T start_w = box[1], start_h = box[2];
  T roi_w = std::max(box[3] - start_w, static_cast<T>(1.));
  T roi_h = std::max(box[4] - start_h, static_cast<T>(1.));
  if (!std::isfinite(roi_w)) roi_w = 1;
  if (!std::isfinite(roi_h)) roi_h = 1;
  const T bin_h = roi_h / static_cast<T>(output), bin_w = roi_w / static_cast<T>(output);
  // Bounded: a huge box samples at most this many points per bin (torchvision would loop on).
  const int grid_h = static_cast<int>(std::min<T>(std::ceil(roi_h / output), 1 << 12));
  const int grid_w = static_cast<int>(std::min<T>(std::ceil(roi_w / output), 1 << 12));
  RoiGrid<T> g;
  g.per_bin = grid_h * grid_w;
  g.count = static_cast<T>(std::max(g.per_bin, 1));
  g.samples.reserve(output * output * g.per_bin);
  for (int ph = 0; ph < output; ++ph) {
    for (int pw = 0; pw < output; ++pw) {
      for (int iy = 0; iy < grid_h; ++iy) {
        const T y = start_h + ph * bin_h + static_cast<T>(iy + .5f) * bin_h / static_cast<T>(grid_h);
        for (int ix = 0; ix < grid_w; ++ix) {
          const T x = start_w + pw * bin_w + static_cast<T>(ix + .5f) * bin_w / static_cast<T>(grid_w);
          g.samples.push_back(Bilinear<T>(height, width, y, x));
        }
      }
    }
  }
  return g;
}

}  // namespace

template <typename T>
void RoiAlignForward(const T* feature, const FeatureShape& shape, const T* boxes, int64_t num_boxes,
                     int output, T* out) {
  const int64_t channels = shape.channels, height = shape.height, width = shape.width;
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t n = 0; n < num_boxes; ++n) {
    const T* box = boxes + n * 5;
    const RoiGrid<T> g = MakeGrid<T>(box, height, width, output);
    const int64_t batch = static_cast<int64_t>(box[0]);
    for (int64_t c = 0; c < channels; ++c) {
      const T* plane = feature + (batch * channels + c) * height * width;
      T* dst = out + (n * channels + c) * output * output;
      for (int bin = 0; bin < output * output; ++bin) {
        T value = 0;
        for (int k = 0; k < g.per_bin; ++k) {
          const Sample<T>& s = g.samples[bin * g.per_bin + k];
          value += s.w1 * plane[s.p1] + s.w2 * plane[s.p2] + s.w3 * plane[s.p3] + s.w4 * plane[s.p4];
        }
        dst[bin] = value / g.count;
      }
    }
  }
}

template <typename T>
void RoiAlignBackward(const T* grad_out, const FeatureShape& shape, const T* boxes, int64_t num_boxes,
                      int output, T* grad_feature) {
  const int64_t channels = shape.channels, height = shape.height, width = shape.width;
  std::vector<RoiGrid<T>> grids;
  for (int64_t n = 0; n < num_boxes; ++n) grids.push_back(MakeGrid<T>(boxes + n * 5, height, width, output));
  // RoIs may overlap: parallel over channels, each thread owning whole feature planes.
#pragma omp parallel for schedule(dynamic, 1)
  for (int64_t c = 0; c < channels; ++c) {
    for (int64_t n = 0; n < num_boxes; ++n) {
      const RoiGrid<T>& g = grids[n];
      const int64_t batch = static_cast<int64_t>(boxes[n * 5]);
      T* plane = grad_feature + (batch * channels + c) * height * width;
      const T* g_bins = grad_out + (n * channels + c) * output * output;
      for (int bin = 0; bin < output * output; ++bin) {
        const T share = g_bins[bin] / g.count;
        for (int k = 0; k < g.per_bin; ++k) {
          const Sample<T>& s = g.samples[bin * g.per_bin + k];
          plane[s.p1] += share * s.w1;
          plane[s.p2] += share * s.w2;
          plane[s.p3] += share * s.w3;
          plane[s.p4] += share * s.w4;
        }
      }
    }
  }
}

template void RoiAlignForward<float>(const float*, const FeatureShape&, const float*, int64_t, int, float*);
template void RoiAlignForward<double>(const double*, const FeatureShape&, const double*, int64_t, int, double*);
template void RoiAlignBackward<float>(const float*, const FeatureShape&, const float*, int64_t, int, float*);
template void RoiAlignBackward<double>(const double*, const FeatureShape&, const double*, int64_t, int, double*);

}  // namespace monolss::detect
