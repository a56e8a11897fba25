#include "plugins/sfm/testing/synthetic_scene.h"

#include <algorithm>
#include <cmath>

namespace rir::sfm::testing {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

// The landmarks image (frame, camera) sees, as indices.
std::vector<int> Visible(const Camera& camera, const Rigid3d& world_from_camera,
                         const std::vector<Eigen::Vector3d>& landmarks) {
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  std::vector<int> out;
  for (size_t i = 0; i < landmarks.size(); ++i) {
    const Eigen::Vector3d p = camera_from_world * landmarks[i];
    if (p.z() < camera.depth_min_m || p.z() > camera.depth_max_m) continue;
    const double u = camera.fx * p.x() / p.z() + camera.cx;
    const double v = camera.fy * p.y() / p.z() + camera.cy;
    if (u < 0 || v < 0 || u > camera.width - 1 || v > camera.height - 1) {
      continue;
    }
    out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace

Rigid3d CameraOnBase(double yaw_deg, double down_deg,
                     const Eigen::Vector3d& translation_m) {
  Eigen::Matrix3d base_from_optical;
  // Columns: optical x (right) = -y_base, y (down) = -z_base, z = x_base.
  base_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ())
          .toRotationMatrix() *
      Eigen::AngleAxisd(down_deg * kDegToRad, Eigen::Vector3d::UnitY())
          .toRotationMatrix() *
      base_from_optical;
  return Rigid3d(Eigen::Quaterniond(r), translation_m);
}

Rig PaperRig() {
  Rig rig;
  const double yaw[4] = {0, 90, 180, 270};
  const double down[4] = {-5, 10, 25, 40};
  for (int c = 0; c < 4; ++c) {
    Camera cam;
    cam.name = "cam" + std::to_string(c);
    cam.fx = cam.fy = 570.3;
    cam.depth_min_m = 0.5;
    cam.depth_max_m = 4.5;
    // A shelf: cameras a few centimetres off the rotation axis.
    const double a = yaw[c] * kDegToRad;
    cam.base_from_camera = CameraOnBase(
        yaw[c], down[c],
        Eigen::Vector3d(0.05 * std::cos(a), 0.05 * std::sin(a), 1.4));
    rig.cameras.push_back(cam);
  }
  return rig;
}

std::vector<Rigid3d> RotateAndMovePath(int stops, int frames_per_turn,
                                       double step_m) {
  std::vector<Rigid3d> path;
  for (int s = 0; s < stops; ++s) {
    for (int k = 0; k < 2 * frames_per_turn; ++k) {
      const double yaw = 2 * M_PI * k / frames_per_turn;
      path.push_back(
          Pose2d{step_m * s - 0.5 * step_m * (stops - 1), 0.0, yaw}.ToRigid3d(
              0.0));
    }
  }
  return path;
}

std::vector<Eigen::Vector3d> RoomLandmarks(const SceneOptions& options,
                                           std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> face(0, 5);
  const double h = options.room_half_size_m;
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < options.landmarks; ++i) {
    const double a = u(*rng) * h, b = u(*rng) * h;
    const double z = (u(*rng) + 1) * 0.5 * options.room_height_m;
    switch (face(*rng)) {
      case 0:
        out.emplace_back(h, a, z);
        break;
      case 1:
        out.emplace_back(-h, a, z);
        break;
      case 2:
        out.emplace_back(a, h, z);
        break;
      case 3:
        out.emplace_back(a, -h, z);
        break;
      case 4:
        out.emplace_back(a, b, 0.0);
        break;
      default:
        out.emplace_back(a, b, options.room_height_m);
        break;
    }
  }
  return out;
}

std::vector<PointMatch> SimulateMatches(
    const Rig& rig, const std::vector<Rigid3d>& world_from_base,
    const std::vector<Eigen::Vector3d>& landmarks, const SceneOptions& options,
    std::mt19937* rng) {
  struct View {
    int frame, camera;
    Rigid3d camera_from_world;
    std::vector<int> visible;  // sorted landmark indices
  };
  std::vector<View> views;
  for (size_t f = 0; f < world_from_base.size(); ++f) {
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      const Rigid3d world_from_camera =
          world_from_base[f] * rig.cameras[c].base_from_camera;
      views.push_back({static_cast<int>(f), static_cast<int>(c),
                       world_from_camera.Inverse(),
                       Visible(rig.cameras[c], world_from_camera, landmarks)});
    }
  }
  std::normal_distribution<double> noise(0.0, options.point_noise_m);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto observe = [&](const View& v, const Eigen::Vector3d& x) {
    return Eigen::Vector3d(
        v.camera_from_world * x +
        Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng)));
  };
  std::vector<PointMatch> matches;
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t j = i + 1; j < views.size(); ++j) {
      std::vector<int> common;
      std::set_intersection(views[i].visible.begin(), views[i].visible.end(),
                            views[j].visible.begin(), views[j].visible.end(),
                            std::back_inserter(common));
      if (static_cast<int>(common.size()) < options.matches_per_pair) continue;
      std::shuffle(common.begin(), common.end(), *rng);
      for (int k = 0; k < options.matches_per_pair; ++k) {
        PointMatch m;
        m.frame_a = views[i].frame;
        m.camera_a = views[i].camera;
        m.frame_b = views[j].frame;
        m.camera_b = views[j].camera;
        m.point_a_m = observe(views[i], landmarks[common[k]]);
        m.point_b_m = observe(views[j], landmarks[common[k]]);
        if (unit(*rng) < options.outlier_fraction) {
          // A wrong match: another landmark the second image sees.
          m.point_b_m =
              observe(views[j], landmarks[common[(k + 1) % common.size()]]);
        }
        matches.push_back(m);
      }
    }
  }
  return matches;
}

Rigid3d RandomPerturbation(double angle_deg, double translation_m,
                           std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis =
      Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized();
  const Eigen::Vector3d t =
      Eigen::Vector3d(n(*rng), n(*rng), n(*rng)).normalized() * translation_m;
  return Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * kDegToRad, axis)), t);
}

}  // namespace rir::sfm::testing
