// Paints a SynthScene with OpenCV: sky, textured road with lane marks, kerbs and grass seen in
// perspective through the scene's camera, then the objects far to near (painter's order):
// vehicles as bodies with cabins and wheels, pedestrians and cyclists as articulated boxes,
// every face shaded by its normal; exposure and sensor noise vary per frame.
#pragma once

#include <opencv2/core.hpp>

#include "monolss/core/synth/synth_scene.h"

namespace monolss::synth {

// A BGR 8-bit image of scene.width x scene.height.
cv::Mat RenderScene(const SynthScene& scene);

}  // namespace monolss::synth
