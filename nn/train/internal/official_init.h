// Internal (torch): the official initialisation of a MonoLSS network trained from scratch:
// DLA-34 and DLAUp convolutions He-normal (std sqrt(2 / (k*k*out))), BatchNorm 1/0, bilinear
// up-sampling kernels (fill_up_weights), heatmap bias -2.19, 2D offset/size heads N(0, 0.001)
// with bias 0, 3D heads Xavier-uniform with bias 0. Uses LibTorch's default generator.
#pragma once

#include "monolss/nn/train/internal/monolss_net.h"

namespace monolss::train {

void InitializeLikeOfficial(MonoLssNetImpl& net);

}  // namespace monolss::train
