#pragma once
// A box room rendered analytically, for the background model's test and
// benchmark: the room [0, 4] x [0, 3] x [0, 2.5] m (walls, floor, ceiling:
// instance 1, unmovable) and a movable box [1.8, 2.2] x [1.3, 1.7] x
// [0, 0.4] m (instance 2) on the floor. Depth is exact (ray-box
// intersection), so the model's render can be compared with it.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <string>

#include "engine/vision/place/background_model.h"
#include "engine/vision/types.h"

namespace rir::background_test {

inline const Eigen::Vector3d kRoomMin(0, 0, 0), kRoomMax(4, 3, 2.5);
inline const Eigen::Vector3d kBoxMin(1.8, 1.3, 0), kBoxMax(2.2, 1.7, 0.4);

inline Camera TestCamera() {
  Camera c;
  c.width = 640, c.height = 480;
  c.fx = c.fy = 570.3, c.cx = 319.5, c.cy = 239.5;
  c.depth_min_m = 0.1, c.depth_max_m = 10;
  return c;
}

inline InstanceTable TestInstances() {
  InstanceTable t;
  t.instances[1] = InstanceInfo{1, "wall", false, {200, 200, 200}, ""};
  t.instances[2] = InstanceInfo{2, "box", true, {0, 0, 255}, ""};
  return t;
}

// Camera at `eye` looking along yaw (about z) and pitch (up positive), x
// right, y down, z forward.
inline Rigid3d LookPose(const Eigen::Vector3d& eye, double yaw_rad,
                        double pitch_rad) {
  const Eigen::Vector3d f(std::cos(pitch_rad) * std::cos(yaw_rad),
                          std::cos(pitch_rad) * std::sin(yaw_rad),
                          std::sin(pitch_rad));
  const Eigen::Vector3d right = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = f.cross(right);
  Eigen::Matrix3d R;
  R.col(0) = right, R.col(1) = down, R.col(2) = f;
  return Rigid3d(Eigen::Quaterniond(R), eye);
}

// Ray parameter t of the exit from the room (o inside) along d.
inline double RoomExit(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 1e-12) t = std::min(t, (kRoomMax[i] - o[i]) / d[i]);
    if (d[i] < -1e-12) t = std::min(t, (kRoomMin[i] - o[i]) / d[i]);
  }
  return t;
}

// Ray parameter of the entry into the box, or infinity (slab test).
inline double BoxEntry(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (o[i] < kBoxMin[i] || o[i] > kBoxMax[i]) {
        return std::numeric_limits<double>::infinity();
      }
      continue;
    }
    double a = (kBoxMin[i] - o[i]) / d[i], b = (kBoxMax[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a), t1 = std::min(t1, b);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// Depth (CV_32FC1, along the optical axis), labels (CV_32SC1) and colour of
// the room, with the movable box when `with_box`.
inline void RenderRoom(const Camera& cam, const Rigid3d& world_from_camera,
                       bool with_box, cv::Mat* depth, cv::Mat* labels,
                       cv::Mat* color) {
  *depth = cv::Mat(cam.height, cam.width, CV_32FC1);
  *labels = cv::Mat(cam.height, cam.width, CV_32SC1);
  *color = cv::Mat(cam.height, cam.width, CV_8UC3);
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d o = world_from_camera.translation;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      // d has unit z in the camera: t is the depth.
      const Eigen::Vector3d d =
          R * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
      double t = RoomExit(o, d);
      int32_t id = 1;
      if (with_box) {
        const double tb = BoxEntry(o, d);
        if (tb < t) t = tb, id = 2;
      }
      depth->at<float>(v, u) = static_cast<float>(t);
      labels->at<int32_t>(v, u) = id;
      const Eigen::Vector3d p = o + t * d;
      color->at<cv::Vec3b>(v, u) =
          id == 2 ? cv::Vec3b(0, 0, 255)
                  : cv::Vec3b(static_cast<uint8_t>(40 * p.z()), 128,
                              static_cast<uint8_t>(50 * p.x()));
    }
  }
}

// The model of the room built from views at four points near its centre,
// all around and from looking down to looking up (the box in view, so its
// surface stays out of the model and the space before it is carved).
// `with_labels` false inserts no label maps (every surface structure).
inline StatusOr<BackgroundModel> BuildRoomModel(double resolution_m,
                                                bool with_labels,
                                                const std::string& made_by) {
  BackgroundOptions o;
  o.resolution_m = resolution_m;
  o.pixel_stride = 4;
  o.max_range_m = 8;
  RIR_ASSIGN_OR_RETURN(BackgroundBuilder b,
                       BackgroundBuilder::Create(o, TestInstances()));
  const Camera cam = TestCamera();
  for (const Eigen::Vector3d& eye :
       {Eigen::Vector3d(1.3, 0.9, 1.4), Eigen::Vector3d(2.8, 0.9, 1.2),
        Eigen::Vector3d(1.2, 2.1, 1.2), Eigen::Vector3d(2.7, 2.2, 1.5)}) {
    for (int i = 0; i < 8; ++i) {
      for (double pitch : {-0.9, -0.3, 0.4}) {
        const Rigid3d pose = LookPose(eye, i * M_PI / 4, pitch);
        cv::Mat depth, labels, color;
        RenderRoom(cam, pose, /*with_box=*/true, &depth, &labels, &color);
        RIR_RETURN_IF_ERROR(b.Insert(cam, pose, depth, color,
                                     with_labels ? labels : cv::Mat()));
      }
    }
  }
  return b.Finish(made_by);
}

}  // namespace rir::background_test
