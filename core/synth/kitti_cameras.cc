#include "monolss/core/synth/kitti_cameras.h"

namespace monolss::synth {
namespace {

KittiCamera MakeCamera(const char* day, const double p2[12], const double r0[9],
                       const double velo_to_cam[12], int width, int height, double share) {
  KittiCamera camera;
  camera.day = day;
  camera.width = width;
  camera.height = height;
  camera.share = share;
  Calibration& c = camera.calib;
  ProjectionMatrix P2;
  for (int i = 0; i < 12; ++i) P2(i / 4, i % 4) = p2[i];
  // P0..P3 share the intrinsics; they differ by the baseline in the 4th column. P2 is exact;
  // P0 has no offset, P1/P3 use KITTI's 0.54 m stereo baseline (grey/colour pairs).
  const double fx = P2(0, 0);
  c.P[0] = P2;
  c.P[0].col(3).setZero();
  c.P[1] = c.P[0];
  c.P[1](0, 3) = -0.54 * fx;
  c.P[2] = P2;
  c.P[3] = P2;
  c.P[3](0, 3) = P2(0, 3) - 0.54 * fx;
  for (bool& has : c.has_P) has = true;
  for (int i = 0; i < 9; ++i) c.R0_rect(i / 3, i % 3) = r0[i];
  for (int i = 0; i < 12; ++i) c.Tr_velo_to_cam(i / 4, i % 4) = velo_to_cam[i];
  c.Tr_imu_to_velo << 9.999976e-01, 7.553071e-04, -2.035826e-03, -8.086759e-01, -7.854027e-04,
      9.998898e-01, -1.482298e-02, 3.195559e-01, 2.024406e-03, 1.482454e-02, 9.998881e-01,
      -7.997231e-01;
  c.has_R0_rect = c.has_Tr_velo_to_cam = c.has_Tr_imu_to_velo = true;
  return camera;
}

}  // namespace

const std::vector<KittiCamera>& KittiCameras() {
  static const std::vector<KittiCamera> kCameras = [] {
    const double p2_0926[12] = {721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791,
                                0, 0, 1, 0.002745884};
    const double r0_0926[9] = {0.9999239, 0.00983776, -0.007445048, -0.009869795, 0.9999421,
                               -0.004278459, 0.007402527, 0.004351614, 0.9999631};
    const double v_0926[12] = {0.007533745, -0.9999714, -0.000616602, -0.004069766, 0.01480249,
                               0.0007280733, -0.9998902, -0.07631618, 0.9998621, 0.00752379,
                               0.01480755, -0.2717806};
    const double p2_0928[12] = {707.0493, 0, 604.0814, 45.75831, 0, 707.0493, 180.5066, -0.3454157,
                                0, 0, 1, 0.004981016};
    const double r0_0928[9] = {0.9999128, 0.01009263, -0.008511932, -0.01012729, 0.9999406,
                               -0.004037671, 0.008470675, 0.004123522, 0.9999556};
    const double v_0928[12] = {0.006927964, -0.9999722, -0.002757829, -0.02457729, -0.001162982,
                               0.002749836, -0.9999955, -0.06127237, 0.9999753, 0.006931141,
                               -0.001143899, -0.3321029};
    const double p2_0929[12] = {718.3351, 0, 600.3891, 44.50382, 0, 718.3351, 181.5122, -0.5951107,
                                0, 0, 1, 0.002616315};
    const double r0_0929[9] = {0.9999478, 0.009791707, -0.002925305, -0.009806939, 0.9999382,
                               -0.005238719, 0.002873828, 0.005267134, 0.999982};
    const double v_0929[12] = {0.007755449, -0.9999694, -0.001014303, -0.007275538, 0.002294056,
                               0.001032122, -0.9999968, -0.06324057, 0.9999673, 0.007753097,
                               0.00230199, -0.2670414};
    const double p2_1003[12] = {718.856, 0, 607.1928, 45.38225, 0, 718.856, 185.2157, -0.1130887,
                                0, 0, 1, 0.003779761};
    const double r0_1003[9] = {0.9999454, 0.007259129, -0.007519551, -0.007292213, 0.9999638,
                               -0.004381729, 0.007487471, 0.004436324, 0.9999621};
    const double v_1003[12] = {0.007967514, -0.9999679, -0.0008462264, -0.01377769, -0.002771053,
                               0.000824171, -0.9999958, -0.05542117, 0.9999644, 0.007969825,
                               -0.002764397, -0.2918589};
    return std::vector<KittiCamera>{
        MakeCamera("2011_09_26", p2_0926, r0_0926, v_0926, 1242, 375, 6057 / 7481.0),
        MakeCamera("2011_09_28", p2_0928, r0_0928, v_0928, 1224, 370, 770 / 7481.0),
        MakeCamera("2011_09_29", p2_0929, r0_0929, v_0929, 1238, 374, 358 / 7481.0),
        MakeCamera("2011_10_03", p2_1003, r0_1003, v_1003, 1241, 376, 296 / 7481.0)};
  }();
  return kCameras;
}

}  // namespace monolss::synth
