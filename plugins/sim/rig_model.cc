#include "plugins/sim/rig_model.h"

#include <cmath>
#include <cstdio>
#include <random>

namespace rir::sim {
namespace {

constexpr double kYawDeg[4] = {0, 90, 180, 270};
constexpr double kPitchDeg[4] = {5, -10, -25, -40};  // positive looks up

// Optical frame (z forward, x right, y down) of a camera looking along base
// +x: x_opt = -y_base, y_opt = -z_base, z_opt = x_base.
Eigen::Matrix3d BaseFromOpticalLevel() {
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  return r;
}

}  // namespace

Rig NominalRig(const RigOptions& o) {
  Rig rig;
  rig.depth_png_scale = 1000.0;
  const double sx = o.width / 640.0, sy = o.height / 480.0;
  for (int i = 0; i < 4; ++i) {
    Camera cam;
    cam.name = "cam" + std::to_string(i);
    cam.width = o.width;
    cam.height = o.height;
    // Scale about pixel corners so the principal point stays centred.
    cam.fx = 570.3 * sx;
    cam.fy = 570.3 * sy;
    cam.cx = (319.5 + 0.5) * sx - 0.5;
    cam.cy = (239.5 + 0.5) * sy - 0.5;
    cam.depth_min_m = 0.5;
    cam.depth_max_m = 4.5;
    const double yaw = kYawDeg[i] * M_PI / 180, pitch = kPitchDeg[i] * M_PI / 180;
    // Pitch up is a negative rotation about base y (x tips towards +z).
    const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()) *
                              BaseFromOpticalLevel();
    const Eigen::Vector3d t(o.radial_offset_m * std::cos(yaw),
                            o.radial_offset_m * std::sin(yaw), o.mount_height_m);
    cam.base_from_camera = Rigid3d(Eigen::Quaterniond(r), t);
    rig.cameras.push_back(cam);
  }
  return rig;
}

Rig TrueRig(const RigOptions& o, uint32_t seed) {
  Rig rig = NominalRig(o);
  std::mt19937 rng(seed * 7919u + 17u);
  std::normal_distribution<double> rot(0, o.perturb_rotation_deg * M_PI / 180);
  std::normal_distribution<double> trans(0, o.perturb_translation_m);
  for (Camera& cam : rig.cameras) {
    const Eigen::Vector3d w(rot(rng), rot(rng), rot(rng));
    const Eigen::Vector3d dt(trans(rng), trans(rng), trans(rng));
    Eigen::Quaterniond dq = Eigen::Quaterniond::Identity();
    if (w.norm() > 0) dq = Eigen::AngleAxisd(w.norm(), w.normalized());
    cam.base_from_camera = Rigid3d(dq * cam.base_from_camera.rotation,
                                   cam.base_from_camera.translation + dt);
  }
  return rig;
}

Status ParseResolution(const std::string& text, int* width, int* height) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 ||
      (x != 'x' && x != 'X') || w < 16 || h < 12 || w > 4096 || h > 4096) {
    return InvalidArgumentError("resolution '" + text +
                                "' is not WIDTHxHEIGHT with 16 <= WIDTH <= 4096 "
                                "and 12 <= HEIGHT <= 4096 (e.g. 640x480)");
  }
  *width = w;
  *height = h;
  return Status::Ok();
}

}  // namespace rir::sim
