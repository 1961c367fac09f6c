// A training frame drawn for inspection (`monolss train --dump-batch`): the augmented network
// input with the heatmap targets overlaid, each object's 2D box and projected 3D centre decoded
// back from its targets, and a caption saying what augmentation was applied. Torch-free.
#pragma once

#include <opencv2/core.hpp>

#include "monolss/nn/train/data/train_frame.h"

namespace monolss::train {

cv::Mat DrawTrainFrame(const TrainFrame& frame, int downsample = 4);

}  // namespace monolss::train
