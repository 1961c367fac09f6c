#include "monolss/nn/train/internal/roi_align.h"

#include "monolss/nn/detect/roi_align.h"

namespace monolss::train {
namespace {

detect::FeatureShape ShapeOf(const std::vector<int64_t>& sizes) {
  return {sizes[0], sizes[1], sizes[2], sizes[3]};
}

// Autograd around the inference engine's RoIAlign kernels.
class RoiAlignFunction : public torch::autograd::Function<RoiAlignFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& feature,
                               const torch::Tensor& boxes, int64_t output) {
    const torch::Tensor f = feature.contiguous();
    const torch::Tensor b = boxes.to(f.dtype()).contiguous();
    TORCH_CHECK(f.dim() == 4 && b.dim() == 2 && b.size(1) == 5, "RoiAlign: bad shapes");
    torch::Tensor out = torch::zeros({b.size(0), f.size(1), output, output}, f.options());
    AT_DISPATCH_FLOATING_TYPES(f.scalar_type(), "RoiAlign", [&] {
      detect::RoiAlignForward<scalar_t>(f.data_ptr<scalar_t>(), ShapeOf(f.sizes().vec()), b.data_ptr<scalar_t>(),
                                        b.size(0), static_cast<int>(output), out.data_ptr<scalar_t>());
    });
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
    AT_DISPATCH_FLOATING_TYPES(grad.scalar_type(), "RoiAlignBackward", [&] {
      detect::RoiAlignBackward<scalar_t>(grad.data_ptr<scalar_t>(), ShapeOf(sizes), boxes.data_ptr<scalar_t>(),
                                         boxes.size(0), output, grad_in.data_ptr<scalar_t>());
    });
    return {grad_in, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor RoiAlign(const torch::Tensor& feature, const torch::Tensor& boxes, int output) {
  return RoiAlignFunction::apply(feature, boxes, static_cast<int64_t>(output));
}

}  // namespace monolss::train
