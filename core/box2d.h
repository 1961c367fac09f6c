// An axis-aligned image box in pixels, KITTI convention (x1, y1) top-left, (x2, y2) bottom-right.
#pragma once

namespace monolss {

struct Box2D {
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;

  double Width() const { return x2 - x1; }
  double Height() const { return y2 - y1; }
};

}  // namespace monolss
