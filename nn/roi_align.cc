#include "nn/roi_align.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace monolss::nn {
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
  const T roi_w = std::max(box[3] - start_w, static_cast<T>(1.));
  const T roi_h = std::max(box[4] - start_h, static_cast<T>(1.));
  const T bin_h = roi_h / static_cast<T>(output), bin_w = roi_w / static_cast<T>(output);
  const int grid_h = static_cast<int>(std::ceil(roi_h / output));
  const int grid_w = static_cast<int>(std::ceil(roi_w / output));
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

template <typename T>
void Forward(const torch::Tensor& feature, const torch::Tensor& boxes, int output,
             torch::Tensor& out) {
  const int64_t channels = feature.size(1), height = feature.size(2), width = feature.size(3);
  const T* input = feature.data_ptr<T>();
  const T* rois = boxes.data_ptr<T>();
  T* result = out.data_ptr<T>();
  at::parallel_for(0, boxes.size(0), 1, [&](int64_t begin, int64_t end) {
    for (int64_t n = begin; n < end; ++n) {
      const T* box = rois + n * 5;
      const RoiGrid<T> g = MakeGrid<T>(box, height, width, output);
      const int64_t batch = static_cast<int64_t>(box[0]);
      for (int64_t c = 0; c < channels; ++c) {
        const T* plane = input + (batch * channels + c) * height * width;
        T* dst = result + (n * channels + c) * output * output;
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
  });
}

template <typename T>
void Backward(const torch::Tensor& grad_out, const torch::Tensor& boxes, int output,
              torch::Tensor& grad_in) {
  const int64_t channels = grad_in.size(1), height = grad_in.size(2), width = grad_in.size(3);
  const T* grad = grad_out.data_ptr<T>();
  const T* rois = boxes.data_ptr<T>();
  T* dst = grad_in.data_ptr<T>();
  // RoIs may overlap: parallel over channels, each thread owning whole feature planes.
  std::vector<RoiGrid<T>> grids;
  for (int64_t n = 0; n < boxes.size(0); ++n) grids.push_back(MakeGrid<T>(rois + n * 5, height, width, output));
  at::parallel_for(0, channels, 1, [&](int64_t begin, int64_t end) {
    for (int64_t c = begin; c < end; ++c) {
      for (int64_t n = 0; n < boxes.size(0); ++n) {
        const RoiGrid<T>& g = grids[n];
        const int64_t batch = static_cast<int64_t>(rois[n * 5]);
        T* plane = dst + (batch * channels + c) * height * width;
        const T* g_bins = grad + (n * channels + c) * output * output;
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
  });
}

class RoiAlignFunction : public torch::autograd::Function<RoiAlignFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& feature,
                               const torch::Tensor& boxes, int64_t output) {
    const torch::Tensor f = feature.contiguous();
    const torch::Tensor b = boxes.to(f.dtype()).contiguous();
    TORCH_CHECK(f.dim() == 4 && b.dim() == 2 && b.size(1) == 5, "RoiAlign: bad shapes");
    torch::Tensor out = torch::zeros({b.size(0), f.size(1), output, output}, f.options());
    AT_DISPATCH_FLOATING_TYPES(f.scalar_type(), "RoiAlign", [&] { Forward<scalar_t>(f, b, output, out); });
    ctx->save_for_backward({b});
    ctx->saved_data["output"] = output;
    ctx->saved_data["sizes"] = f.sizes().vec();
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const torch::Tensor boxes = ctx->get_saved_variables()[0];
    const int output = static_cast<int>(ctx->saved_data["output"].toInt());
    const std::vector<int64_t> sizes = ctx->saved_data["sizes"].toIntVector();
    const torch::Tensor grad = grads[0].contiguous();
    torch::Tensor grad_in = torch::zeros(sizes, grad.options());
    AT_DISPATCH_FLOATING_TYPES(grad.scalar_type(), "RoiAlignBackward",
                               [&] { Backward<scalar_t>(grad, boxes, output, grad_in); });
    return {grad_in, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor RoiAlign(const torch::Tensor& feature, const torch::Tensor& boxes, int output) {
  return RoiAlignFunction::apply(feature, boxes, static_cast<int64_t>(output));
}

}  // namespace monolss::nn
