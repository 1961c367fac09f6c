#include "monolss/core/synth/synth_scene.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "monolss/core/iou.h"

namespace monolss::synth {
namespace {

// KITTI's object classes the generator can place, with their dimension statistics (mean and
// standard deviation of h, w, l over all 7481 training labels).
struct SynthClassPrior {
  const char* name;
  double frequency;  // relative frequency among the placeable classes
  double h, w, l, h_sd, w_sd, l_sd;
};

// Dimension statistics computed from the 7481 KITTI training label files (label_2): count,
// mean and standard deviation of h, w, l per class. Frequencies are the label counts.
const std::vector<SynthClassPrior> kPriors = {
    {"Car", 28742, 1.526, 1.629, 3.884, 0.137, 0.102, 0.426},
    {"Van", 2914, 2.207, 1.902, 5.078, 0.325, 0.173, 0.831},
    {"Truck", 1094, 3.252, 2.585, 10.109, 0.449, 0.216, 2.858},
    {"Pedestrian", 4487, 1.761, 0.660, 0.842, 0.113, 0.143, 0.235},
    {"Cyclist", 1627, 1.737, 0.597, 1.764, 0.095, 0.124, 0.177},
};

double Clamp(double v, double lo, double hi) { return std::min(hi, std::max(lo, v)); }

// Quantised to KITTI's 2 decimals, so that the written labels are exact: the label's 2D box is
// then the projection of its own rounded 3D box. The box stands on the ground.
void QuantiseOnGround(const GroundPlane& ground, Box3D* b) {
  const auto round2 = [](double v) { return std::round(v * 100) / 100; };
  b->h = round2(b->h), b->w = round2(b->w), b->l = round2(b->l), b->x = round2(b->x), b->z = round2(b->z);
  b->ry = round2(WrapAngle(b->ry));
  if (b->ry < -M_PI) b->ry += 0.01;  // keep [-pi, pi)
  b->y = round2(ground.YAt(b->x, b->z));
}

class SceneDrawer {
 public:
  SceneDrawer(uint64_t seed, const SynthSceneOptions& options)
      : rng_(seed), options_(options) {
    for (const SynthClassPrior& p : kPriors) {
      if (std::find(options.classes.begin(), options.classes.end(), p.name) !=
          options.classes.end()) {
        priors_.push_back(&p);
        weights_.push_back(p.frequency);
      }
    }
  }

  SynthScene Draw(uint64_t appearance_seed) {
    SynthScene scene;
    // The recording day, in KITTI's proportions.
    std::vector<double> shares;
    for (const KittiCamera& c : KittiCameras()) shares.push_back(c.share);
    scene.camera_index = std::discrete_distribution<int>(shares.begin(), shares.end())(rng_);
    const KittiCamera& camera = KittiCameras()[scene.camera_index];
    scene.calib = camera.calib;
    scene.width = options_.width > 0 ? options_.width : camera.width;
    scene.height = options_.height > 0 ? options_.height : camera.height;
    if (options_.camera) {
      scene.camera_index = -1;
      scene.calib = CalibrationFromCamera(*options_.camera);
    }

    // Camera ~1.65 m above the ground, small pitch and roll.
    const double pitch = Normal(0, 0.012), roll = Normal(0, 0.008);
    scene.ground.normal = Eigen::Vector3d(-std::sin(roll), std::cos(roll) * std::cos(pitch),
                                          std::cos(roll) * std::sin(pitch))
                              .normalized();
    scene.ground.height = 1.65 + Normal(0, 0.04);
    scene.road_half_width = Uniform(3.5, 7.0);
    scene.road_x0 = Uniform(-0.4, 0.4) * scene.road_half_width;
    scene.road_slope = Normal(0, 0.04);
    const Eigen::Vector3d light =
        Eigen::Vector3d(Uniform(-0.8, 0.8), -1.0, Uniform(-0.8, 0.2)).normalized();
    scene.light = {light.x(), light.y(), light.z()};
    scene.exposure = Uniform(0.75, 1.2);
    scene.appearance_seed = appearance_seed;

    const int wanted = 3 + static_cast<int>(Uniform(0, 11));
    for (int attempt = 0; attempt < 200 && static_cast<int>(scene.objects.size()) < wanted;
         ++attempt) {
      SynthObject object;
      if (Place(scene, &object)) scene.objects.push_back(object);
    }
    return scene;
  }

 private:
  double Uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  double Normal(double mean, double sd) { return std::normal_distribution<double>(mean, sd)(rng_); }
  bool Chance(double p) { return Uniform(0, 1) < p; }

  std::array<double, 3> RandomColour(const std::string& type) {
    if (type == "Pedestrian" || type == "Cyclist") {
      return {Uniform(20, 220), Uniform(20, 220), Uniform(20, 220)};
    }
    // Car paints: mostly greys, whites, blacks and a few saturated colours.
    static const std::array<double, 3> kPaints[] = {
        {235, 235, 235}, {30, 30, 32},  {150, 150, 155}, {90, 90, 95},  {40, 40, 160},
        {140, 60, 20},   {40, 110, 40}, {60, 170, 210},  {200, 200, 190}};
    const auto& base = kPaints[std::uniform_int_distribution<int>(0, 8)(rng_)];
    return {Clamp(base[0] + Normal(0, 10), 0, 255), Clamp(base[1] + Normal(0, 10), 0, 255),
            Clamp(base[2] + Normal(0, 10), 0, 255)};
  }

  bool Place(const SynthScene& scene, SynthObject* object) {
    const SynthClassPrior& prior =
        *priors_[std::discrete_distribution<int>(weights_.begin(), weights_.end())(rng_)];
    object->type = prior.name;
    Box3D& b = object->box;
    b.h = Clamp(Normal(prior.h, prior.h_sd), 0.6 * prior.h, 1.4 * prior.h);
    b.w = Clamp(Normal(prior.w, prior.w_sd), 0.6 * prior.w, 1.4 * prior.w);
    b.l = Clamp(Normal(prior.l, prior.l_sd), 0.6 * prior.l, 1.4 * prior.l);
    b.z = 4 + 66 * std::pow(Uniform(0, 1), 1.3);  // nearer objects a little more often
    const double road_x = scene.road_x0 + scene.road_slope * b.z;
    const double road_heading = -M_PI / 2 + std::atan(scene.road_slope);
    const bool vehicle = prior.name != std::string("Pedestrian") &&
                         prior.name != std::string("Cyclist");
    const double hw = scene.road_half_width;
    if (vehicle) {
      // In a lane, or parked along the kerb; either direction along the road.
      const bool in_lane = Chance(0.75);
      const double lane = in_lane ? Uniform(-hw + 1.2, hw - 1.2) : (Chance(0.5) ? -1 : 1) * (hw - 1.0);
      b.x = road_x + lane;
      b.ry = road_heading + (lane > 0 && Chance(0.7) ? M_PI : 0) + Normal(0, 0.08);
      object->speed = in_lane ? Uniform(6, 14) : 0;
      if (Chance(0.12)) b.ry = Uniform(-M_PI, M_PI), object->speed = 0;  // turning, parked across
    } else if (prior.name == std::string("Cyclist")) {
      b.x = road_x + (Chance(0.5) ? -1 : 1) * Uniform(hw - 2.0, hw + 0.5);
      b.ry = road_heading + (Chance(0.5) ? M_PI : 0) + Normal(0, 0.12);
      object->speed = Uniform(3, 6);
    } else {
      b.x = road_x + (Chance(0.8) ? (Chance(0.5) ? -1 : 1) * Uniform(hw + 0.3, hw + 3.5)
                                  : Uniform(-hw, hw));
      b.ry = Uniform(-M_PI, M_PI);
      object->speed = Chance(0.7) ? Uniform(0.8, 1.8) : 0;
    }
    // Quantised to KITTI's 2 decimals, so that the written labels are exact: the label's 2D box
    // is then the projection of its own rounded 3D box.
    QuantiseOnGround(scene.ground, &b);
    // Must be (at least partly) in the view and not overlap anything in bird's-eye view.
    const std::optional<Box2D> box = ProjectedImageBox(b, scene.calib.P2(), scene.width,
                                                       scene.height);
    if (!box || box->Width() < 1 || box->Height() < 1) return false;
    if (ProjectedHull(b, scene.calib.P2()).empty()) return false;
    Box3D padded = b;
    padded.l += 0.6;
    padded.w += 0.6;
    for (const SynthObject& other : scene.objects) {
      if (BevIntersectionArea(padded, other.box) > 0) return false;
    }
    object->colour = RandomColour(object->type);
    object->phase = Uniform(0, 2 * M_PI);
    return true;
  }

  std::mt19937_64 rng_;
  const SynthSceneOptions& options_;
  std::vector<const SynthClassPrior*> priors_;
  std::vector<double> weights_;
};

// Fills truncation, occlusion and the KITTI labels from the silhouettes (projected hulls):
// an id buffer painted far to near tells which pixels of each object stay visible.
void Label(SynthScene* scene, const SynthSceneOptions& options) {
  const ProjectionMatrix& P = scene->calib.P2();
  const cv::Rect image_rect(0, 0, scene->width, scene->height);
  cv::Mat ids(scene->height, scene->width, CV_16U, cv::Scalar(0));
  std::vector<std::vector<cv::Point>> hulls(scene->objects.size());
  std::vector<double> own_pixels(scene->objects.size(), 0);
  for (size_t i = 0; i < scene->objects.size(); ++i) {
    SynthObject& o = scene->objects[i];
    const std::vector<Eigen::Vector2d> hull = ProjectedHull(o.box, P);
    std::vector<cv::Point2f> hull_f;
    for (const Eigen::Vector2d& p : hull) {
      hull_f.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      hulls[i].emplace_back(cvRound(p.x()), cvRound(p.y()));
    }
    const std::vector<cv::Point2f> image_f = {
        {0, 0}, {float(scene->width), 0}, {float(scene->width), float(scene->height)},
        {0, float(scene->height)}};
    std::vector<cv::Point2f> inside;
    const double full_area = cv::contourArea(hull_f);
    const double inside_area =
        full_area > 0 ? cv::intersectConvexConvex(hull_f, image_f, inside, true) : 0;
    o.truncation = full_area > 0 ? Clamp(1 - std::max(0.0, inside_area) / full_area, 0, 1) : 1;
    // The object's own pixels in the image.
    const cv::Rect bounds = cv::boundingRect(hulls[i]) & image_rect;
    if (bounds.area() > 0) {
      cv::Mat own(bounds.size(), CV_8U, cv::Scalar(0));
      std::vector<cv::Point> shifted;
      for (const cv::Point& p : hulls[i]) shifted.push_back(p - bounds.tl());
      cv::fillConvexPoly(own, shifted, cv::Scalar(1));
      own_pixels[i] = cv::countNonZero(own);
    }
    cv::fillConvexPoly(ids, hulls[i], cv::Scalar(static_cast<double>(i + 1)));
  }
  std::vector<double> visible(scene->objects.size(), 0);
  for (int r = 0; r < ids.rows; ++r) {
    const uint16_t* row = ids.ptr<uint16_t>(r);
    for (int c = 0; c < ids.cols; ++c) {
      if (row[c] > 0) visible[row[c] - 1] += 1;
    }
  }

  scene->labels.clear();
  for (size_t i = 0; i < scene->objects.size(); ++i) {
    SynthObject& o = scene->objects[i];
    o.occluded_fraction = own_pixels[i] > 0 ? Clamp(1 - visible[i] / own_pixels[i], 0, 1) : 1;
    if (visible[i] < 20 || o.occluded_fraction > 0.9) continue;  // hidden: not annotated
    const std::optional<Box2D> box = ProjectedImageBox(o.box, P, scene->width, scene->height);
    if (!box) continue;
    KittiObject label;
    label.box = *box;
    if (box->Height() < options.min_label_height || o.box.z > options.max_label_depth) {
      label.type = "DontCare";
      label.truncated = -1;
      label.occluded = -1;
      label.alpha = -10;
      label.box3d = Box3D{-1, -1, -1, -1000, -1000, -1000, -10};
    } else {
      label.type = o.type;
      label.truncated = o.truncation;
      label.occluded = OcclusionLevel(o.occluded_fraction);
      label.box3d = o.box;
      label.alpha = AlphaFromRotationY(o.box.ry, o.box.x, o.box.z);
    }
    scene->labels.push_back(label);
  }
  // KITTI lists DontCare regions last.
  std::stable_partition(scene->labels.begin(), scene->labels.end(),
                        [](const KittiObject& l) { return l.type != "DontCare"; });
}

}  // namespace

std::string SynthSceneOptions::Validate() const {
  if (classes.empty()) return "no classes to place";
  for (const std::string& c : classes) {
    bool known = false;
    for (const SynthClassPrior& p : kPriors) known = known || c == p.name;
    if (!known) return "cannot place class '" + c + "' (known: Car, Van, Truck, Pedestrian, Cyclist)";
  }
  if ((width > 0) != (height > 0) || width < 0 || width > 8192 || height > 8192 ||
      (width > 0 && (width < 64 || height < 64))) {
    return "image size must be 64..8192 pixels each way";
  }
  if (!(min_label_height >= 0) || !(max_label_depth > 0)) return "invalid DontCare limits";
  if (camera) {
    if (width == 0) return "a camera of one's own needs the image size";
    if (const std::string problem = camera->Problem(width, height); !problem.empty()) return "camera: " + problem;
    if (camera->HasDistortion()) return "the renderer draws pinhole cameras only (no distortion)";
  }
  return "";
}

uint64_t FrameSeed(uint64_t seed, int frame_index, uint64_t stream) {
  uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (static_cast<uint64_t>(frame_index) * 4 + stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::vector<Eigen::Vector2d> ProjectedHull(const Box3D& box, const ProjectionMatrix& P) {
  const Eigen::Matrix<double, 3, 8> corners = BoxCorners(box);
  std::vector<cv::Point2f> points;  // OpenCV's hull takes float or int points
  for (int i = 0; i < 8; ++i) {
    const std::optional<Eigen::Vector2d> uv = ProjectPoint(P, corners.col(i));
    if (!uv || corners(2, i) < 0.1) return {};
    points.emplace_back(static_cast<float>(uv->x()), static_cast<float>(uv->y()));
  }
  std::vector<cv::Point2f> hull;
  cv::convexHull(points, hull);
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point2f& p : hull) out.emplace_back(p.x, p.y);
  return out;
}

int OcclusionLevel(double occluded_fraction) {
  if (occluded_fraction < 0.15) return 0;
  if (occluded_fraction < 0.5) return 1;
  return 2;
}

namespace {

void SortAndLabel(SynthScene* scene, const SynthSceneOptions& options) {
  // Painter's order: far to near.
  std::stable_sort(scene->objects.begin(), scene->objects.end(),
                   [](const SynthObject& a, const SynthObject& b) {
                     return std::hypot(a.box.x, a.box.z) > std::hypot(b.box.x, b.box.z);
                   });
  Label(scene, options);
}

}  // namespace

SynthScene GenerateScene(uint64_t seed, int frame_index, const SynthSceneOptions& options) {
  SceneDrawer drawer(FrameSeed(seed, frame_index, 0), options);
  SynthScene scene = drawer.Draw(FrameSeed(seed, frame_index, 1));
  SortAndLabel(&scene, options);
  return scene;
}

SynthScene GenerateSequenceFrame(uint64_t seed, int sequence_index, int step, const SynthSceneOptions& options) {
  SceneDrawer drawer(FrameSeed(seed, sequence_index, 0), options);
  SynthScene scene = drawer.Draw(FrameSeed(seed, sequence_index, 1));
  std::mt19937_64 rng(FrameSeed(seed, sequence_index, 2));
  const double t = step * kSequenceFrameSeconds;
  const double ego = std::uniform_real_distribution<double>(5, 12)(rng) * t;  // metres driven
  const double road_angle = std::atan(scene.road_slope);
  // The road's grade changes slowly along the drive: the ground plane turns about the camera's
  // x axis (a few degrees over ten seconds), the camera staying at its height above it.
  const double pitch = std::normal_distribution<double>(0, 0.004)(rng) * t;
  const Eigen::Vector3d n = scene.ground.normal;
  scene.ground.normal = Eigen::Vector3d(n.x(), n.y() * std::cos(pitch) - n.z() * std::sin(pitch),
                                        n.y() * std::sin(pitch) + n.z() * std::cos(pitch));
  std::vector<SynthObject> moved;
  for (SynthObject object : scene.objects) {
    Box3D& b = object.box;
    // Along its heading (KITTI: ry = 0 faces +x, -pi/2 faces +z), minus the camera's own drive
    // along the road; the road and the ground plane stay where they are relative to the camera.
    b.x += object.speed * t * std::cos(b.ry) - ego * std::sin(road_angle);
    b.z += -object.speed * t * std::sin(b.ry) - ego * std::cos(road_angle);
    QuantiseOnGround(scene.ground, &b);
    if (!ProjectedHull(b, scene.calib.P2()).empty()) moved.push_back(object);
  }
  scene.objects = moved;
  SortAndLabel(&scene, options);
  return scene;
}

}  // namespace monolss::synth
