#include "monolss/core/synth/synth_render.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace monolss::synth {
namespace {

using Colour = cv::Vec3d;  // BGR

// A deterministic value in [-1, 1] for an integer lattice cell.
double Hash(int64_t x, int64_t z, uint64_t seed) {
  uint64_t h = seed ^ (static_cast<uint64_t>(x) * 0x9e3779b97f4a7c15ULL) ^
               (static_cast<uint64_t>(z) * 0xc2b2ae3d27d4eb4fULL);
  h = (h ^ (h >> 31)) * 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 29;
  return (h & 0xffff) / 32767.5 - 1.0;
}

Colour FromArray(const std::array<double, 3>& c) { return {c[0], c[1], c[2]}; }

cv::Vec3b Saturate(const Colour& c) {
  return {cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
          cv::saturate_cast<uchar>(c[2])};
}

void PaintBackground(const SynthScene& scene, cv::Mat* image) {
  const ProjectionMatrix& P = scene.calib.P2();
  const Eigen::Matrix3d K_inv = P.leftCols<3>().inverse();
  const Eigen::Vector3d centre = -K_inv * P.col(3);
  const Eigen::Vector3d& n = scene.ground.normal;
  const double plane_offset = scene.ground.height - n.dot(centre);
  const uint64_t seed = scene.appearance_seed;
  const Colour sky_top(200 + 30 * Hash(1, 0, seed), 150 + 20 * Hash(2, 0, seed), 90);
  const Colour horizon(215, 205, 195);
  const Colour asphalt = Colour(1, 1, 1) * (85 + 15 * Hash(3, 0, seed));
  const Colour pavement(150 + 10 * Hash(4, 0, seed), 160, 165);
  const Colour grass(50 + 15 * Hash(5, 0, seed), 110 + 20 * Hash(6, 0, seed), 70);
  const double hw = scene.road_half_width;
  const bool centre_line = hw > 4.5;

  const Eigen::Vector3d du = K_inv.col(0);
  for (int v = 0; v < image->rows; ++v) {
    cv::Vec3b* row = image->ptr<cv::Vec3b>(v);
    const Eigen::Vector3d d0 = K_inv * Eigen::Vector3d(0.5, v + 0.5, 1.0);
    const double nd0 = n.dot(d0), ndu = n.dot(du);
    for (int u = 0; u < image->cols; ++u) {
      const double nd = nd0 + u * ndu;
      const double s = nd > 1e-6 ? plane_offset / nd : 1e9;
      if (s > 300) {  // sky, brightening towards the horizon
        const double t = std::clamp(v / (0.45 * image->rows), 0.0, 1.0);
        row[u] = Saturate(sky_top * (1 - t) + horizon * t);
        continue;
      }
      const Eigen::Vector3d d = d0 + u * du;
      const double gx = centre.x() + s * d.x(), gz = centre.z() + s * d.z();
      const double rel = gx - (scene.road_x0 + scene.road_slope * gz);
      const double ax = std::fabs(rel);
      Colour c;
      // Texture detail fades with distance (no aliasing far away).
      const double detail = std::clamp(1.5 - s / 40, 0.2, 1.0);
      if (ax < hw) {
        const double grain = Hash(static_cast<int64_t>(std::floor(gx * 4)),
                                  static_cast<int64_t>(std::floor(gz * 4)), seed);
        c = asphalt * (1 + 0.07 * grain * detail);
        const bool edge_line = ax > hw - 0.35 && ax < hw - 0.2;
        const bool dashes = std::fmod(std::fabs(gz), 9.0) < 3.0;
        const bool middle = centre_line && ax < 0.07 && dashes;
        if (edge_line || middle) c = Colour(225, 225, 225);
      } else if (ax < hw + 3.2) {
        const bool joint = std::fmod(std::fabs(gz), 1.5) < 0.05 || ax < hw + 0.15;
        c = joint ? pavement * 0.8 : pavement * (1 + 0.05 * Hash(int64_t(gz * 2), 7, seed));
      } else {
        const double grain = Hash(static_cast<int64_t>(std::floor(gx * 2)),
                                  static_cast<int64_t>(std::floor(gz * 2)), seed + 1);
        c = grass * (1 + 0.18 * grain * detail);
      }
      const double fog = std::exp(-s / 140);
      row[u] = Saturate(c * fog + horizon * (1 - fog));
    }
  }
}

// One axis-aligned part in the object frame: a along the length (front +), h the height above
// the ground, b across the width.
struct Part {
  double a0, a1, h0, h1, b0, b1;
  Colour colour;
  Colour top_colour{-1, -1, -1};  // < 0: same as colour
};

struct Face {
  std::vector<cv::Point> polygon;
  double depth;
  Colour colour;
};

class ObjectPainter {
 public:
  ObjectPainter(const SynthScene& scene, const SynthObject& object)
      : P_(scene.calib.P2()), object_(object) {
    const Eigen::Vector3d light(scene.light[0], scene.light[1], scene.light[2]);
    light_ = light;
    c_ = std::cos(object.box.ry);
    s_ = std::sin(object.box.ry);
  }

  Eigen::Vector3d ToCamera(double a, double h, double b) const {
    const Box3D& box = object_.box;
    return {c_ * a + s_ * b + box.x, box.y - h, -s_ * a + c_ * b + box.z};
  }

  void AddBox(const Part& p) {
    const Eigen::Vector3d axis_a(c_, 0, -s_), axis_b(s_, 0, c_), up(0, -1, 0);
    struct Side {
      Eigen::Vector3d normal;
      std::array<std::array<double, 3>, 4> corners;  // (a, h, b)
      bool top;
    };
    const Side sides[6] = {
        {axis_a, {{{p.a1, p.h0, p.b0}, {p.a1, p.h0, p.b1}, {p.a1, p.h1, p.b1}, {p.a1, p.h1, p.b0}}}, false},
        {-axis_a, {{{p.a0, p.h0, p.b0}, {p.a0, p.h0, p.b1}, {p.a0, p.h1, p.b1}, {p.a0, p.h1, p.b0}}}, false},
        {axis_b, {{{p.a0, p.h0, p.b1}, {p.a1, p.h0, p.b1}, {p.a1, p.h1, p.b1}, {p.a0, p.h1, p.b1}}}, false},
        {-axis_b, {{{p.a0, p.h0, p.b0}, {p.a1, p.h0, p.b0}, {p.a1, p.h1, p.b0}, {p.a0, p.h1, p.b0}}}, false},
        {up, {{{p.a0, p.h1, p.b0}, {p.a1, p.h1, p.b0}, {p.a1, p.h1, p.b1}, {p.a0, p.h1, p.b1}}}, true},
        {-up, {{{p.a0, p.h0, p.b0}, {p.a1, p.h0, p.b0}, {p.a1, p.h0, p.b1}, {p.a0, p.h0, p.b1}}}, false},
    };
    for (const Side& side : sides) {
      Face face;
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      bool ok = true;
      for (const auto& k : side.corners) {
        const Eigen::Vector3d X = ToCamera(k[0], k[1], k[2]);
        centre += X / 4;
        const std::optional<Eigen::Vector2d> uv = ProjectPoint(P_, X);
        if (!uv || X.z() < 0.2) {
          ok = false;
          break;
        }
        face.polygon.emplace_back(cvRound(uv->x()), cvRound(uv->y()));
      }
      // Back faces (turned away from the camera) are not drawn.
      if (!ok || side.normal.dot(-centre) <= 0) continue;
      const Colour base = side.top && p.top_colour[0] >= 0 ? p.top_colour : p.colour;
      const double shade = 0.45 + 0.55 * std::max(0.0, side.normal.dot(light_));
      face.colour = base * shade;
      face.depth = centre.norm();
      faces_.push_back(std::move(face));
    }
  }

  // A wheel as a ring of the given radius, in the plane of the length and height axes.
  void AddWheel(double a, double radius, double b) {
    Face face;
    Eigen::Vector3d centre = ToCamera(a, radius, b);
    for (int k = 0; k < 16; ++k) {
      const double t = 2 * M_PI * k / 16;
      const std::optional<Eigen::Vector2d> uv =
          ProjectPoint(P_, ToCamera(a + radius * std::cos(t), radius + radius * std::sin(t), b));
      if (!uv) return;
      face.polygon.emplace_back(cvRound(uv->x()), cvRound(uv->y()));
    }
    face.depth = centre.norm();
    face.colour = Colour(20, 20, 20);
    rings_.push_back(std::move(face));
  }

  void Paint(cv::Mat* image) {
    std::sort(faces_.begin(), faces_.end(),
              [](const Face& x, const Face& y) { return x.depth > y.depth; });
    for (const Face& face : faces_) {
      cv::fillConvexPoly(*image, face.polygon, cv::Scalar(face.colour[0], face.colour[1],
                                                          face.colour[2]),
                         cv::LINE_AA);
    }
    for (const Face& ring : rings_) {
      cv::polylines(*image, ring.polygon, true, cv::Scalar(20, 20, 20), 2, cv::LINE_AA);
    }
  }

 private:
  const ProjectionMatrix& P_;
  const SynthObject& object_;
  Eigen::Vector3d light_;
  double c_, s_;
  std::vector<Face> faces_, rings_;
};

void AddVehicle(const SynthObject& o, ObjectPainter* painter) {
  const double l = o.box.l, w = o.box.w, h = o.box.h;
  const Colour body = FromArray(o.colour);
  const Colour glass(70, 55, 45), tyre(25, 25, 25);
  const double wheel_h = std::min(0.8, 0.42 * h);
  for (double a : {0.32 * l, -0.32 * l}) {
    for (double side : {-1.0, 1.0}) {
      const double b_outer = side * w / 2, b_inner = side * (w / 2 - 0.22);
      painter->AddBox({a - wheel_h / 2, a + wheel_h / 2, 0, wheel_h, std::min(b_outer, b_inner),
                       std::max(b_outer, b_inner), tyre});
    }
  }
  if (o.type == "Truck") {
    painter->AddBox({-l / 2, 0.22 * l, 0.25 * h, h, -w / 2, w / 2, body * 0.9 + Colour(20, 20, 20)});
    painter->AddBox({0.25 * l, l / 2, 0.2 * h, 0.55 * h, -w / 2, w / 2, body});
    painter->AddBox({0.25 * l, l / 2 - 0.05 * l, 0.55 * h, 0.85 * h, -0.47 * w, 0.47 * w, glass, body});
    return;
  }
  const bool van = o.type == "Van";
  painter->AddBox({-l / 2, l / 2, 0.2 * h, 0.58 * h, -w / 2, w / 2, body});
  const double cabin_back = van ? -0.5 * l : -0.3 * l, cabin_front = van ? 0.3 * l : 0.2 * l;
  painter->AddBox({cabin_back, cabin_front, 0.58 * h, h, -0.46 * w, 0.46 * w,
                   van ? body * 0.95 : glass, body});
}

void AddPedestrian(const SynthObject& o, ObjectPainter* painter) {
  const double l = o.box.l, w = o.box.w, h = o.box.h;
  const Colour clothes = FromArray(o.colour), trousers = FromArray(o.colour) * 0.45;
  const Colour skin(120, 150, 200);
  const double stride = 0.18 * std::sin(o.phase) * l;
  const double leg = 0.11;
  painter->AddBox({stride - leg, stride + leg, 0, 0.5 * h, -0.32 * w, -0.04 * w, trousers});
  painter->AddBox({-stride - leg, -stride + leg, 0, 0.5 * h, 0.04 * w, 0.32 * w, trousers});
  painter->AddBox({-0.16, 0.16, 0.5 * h, 0.82 * h, -0.36 * w, 0.36 * w, clothes});
  painter->AddBox({-stride / 2 - 0.05, -stride / 2 + 0.05, 0.52 * h, 0.8 * h, -0.5 * w, -0.37 * w, clothes});
  painter->AddBox({stride / 2 - 0.05, stride / 2 + 0.05, 0.52 * h, 0.8 * h, 0.37 * w, 0.5 * w, clothes});
  painter->AddBox({-0.1, 0.1, 0.85 * h, h, -0.1, 0.1, skin});
}

void AddCyclist(const SynthObject& o, ObjectPainter* painter) {
  const double l = o.box.l, h = o.box.h;
  const Colour clothes = FromArray(o.colour), frame(40, 40, 160), skin(120, 150, 200);
  const double r = std::min(0.34, 0.2 * l);
  painter->AddWheel(l / 2 - r, r, 0);
  painter->AddWheel(-l / 2 + r, r, 0);
  painter->AddBox({-l / 2 + r, l / 2 - r, r - 0.03, r + 0.03, -0.03, 0.03, frame});
  painter->AddBox({-0.05, 0.05, r, 0.55 * h, -0.03, 0.03, frame});
  const double pedal = 0.12 * std::sin(o.phase);
  painter->AddBox({pedal - 0.06, pedal + 0.06, 0.15, 0.55 * h, -0.18, -0.06, clothes * 0.5});
  painter->AddBox({-pedal - 0.06, -pedal + 0.06, 0.15, 0.55 * h, 0.06, 0.18, clothes * 0.5});
  painter->AddBox({-0.1, 0.25, 0.55 * h, 0.85 * h, -0.18, 0.18, clothes});
  painter->AddBox({0.08, 0.28, 0.87 * h, h, -0.1, 0.1, skin});
}

// Sensor noise: a fixed noise tile (the same in every process) placed at a per-frame offset.
const cv::Mat& NoiseTile() {
  static const cv::Mat tile = [] {
    cv::Mat noise(256, 256, CV_16SC3);
    cv::RNG rng(12345);
    rng.fill(noise, cv::RNG::NORMAL, 0, 4);
    return noise;
  }();
  return tile;
}

}  // namespace

cv::Mat RenderScene(const SynthScene& scene) {
  cv::Mat image(scene.height, scene.width, CV_8UC3);
  PaintBackground(scene, &image);
  for (const SynthObject& object : scene.objects) {
    ObjectPainter painter(scene, object);
    if (object.type == "Pedestrian") {
      AddPedestrian(object, &painter);
    } else if (object.type == "Cyclist") {
      AddCyclist(object, &painter);
    } else {
      AddVehicle(object, &painter);
    }
    painter.Paint(&image);
  }
  // Exposure, then noise.
  cv::Mat shaded;
  image.convertTo(shaded, CV_16SC3, scene.exposure);
  const cv::Mat& tile = NoiseTile();
  const int dx = static_cast<int>(scene.appearance_seed % 256);
  const int dy = static_cast<int>((scene.appearance_seed >> 8) % 256);
  for (int y = 0; y < shaded.rows; ++y) {
    cv::Vec3s* row = shaded.ptr<cv::Vec3s>(y);
    const cv::Vec3s* noise = tile.ptr<cv::Vec3s>((y + dy) % 256);
    for (int x = 0; x < shaded.cols; ++x) row[x] += noise[(x + dx) % 256];
  }
  shaded.convertTo(image, CV_8UC3);
  return image;
}

}  // namespace monolss::synth
