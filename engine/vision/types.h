#pragma once
// Payload types of the vision layer. Conventions (design §4, ROS REP-103):
//  - world: z up, floor at z = 0; base: x forward, y left, z up;
//  - camera optical frame: z forward, x right, y down;
//  - poses are named b_from_a: x_b = R * x_a + t;
//  - colour 8-bit BGR, depth float metres (0 = invalid), labels int32
//    instance ids (0 = no label).
// Each type has a registered key (RIR_DECLARE_TYPE_KEY) and save/load
// functions registered by RegisterVisionTypes() (vision_types_io.h).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/runtime/packet.h"

namespace rir {

// A rigid transform b_from_a: x_b = rotation * x_a + translation.
struct Rigid3d {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // unit
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         // metres

  Rigid3d() = default;
  Rigid3d(const Eigen::Quaterniond& r, const Eigen::Vector3d& t)
      : rotation(r.normalized()), translation(t) {}
  static Rigid3d FromMatrix(const Eigen::Matrix4d& m);
  Eigen::Matrix4d ToMatrix() const;
  Eigen::Isometry3d ToIsometry() const;

  Rigid3d Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& x) const {
    return rotation * x + translation;
  }
  // c_from_a = c_from_b * b_from_a.
  Rigid3d operator*(const Rigid3d& b_from_a) const;
};

// Rotation angle of the relative rotation between two poses, in degrees.
double RotationDistanceDeg(const Rigid3d& a, const Rigid3d& b);

// The robot base pose on the floor: x, y (metres), yaw about z (radians).
struct Pose2d {
  double x_m = 0, y_m = 0, yaw_rad = 0;
  // world_from_base with the given base height.
  Rigid3d ToRigid3d(double height_m = 0.0) const;
};

// One pinhole RGB-D camera (colour and depth registered to it).
struct Camera {
  std::string name = "cam0";  // also the folder name in a rig sequence
  int width = 640, height = 480;
  double fx = 570.3, fy = 570.3, cx = 319.5, cy = 239.5;  // pixels
  double depth_min_m = 0.5, depth_max_m = 4.5;
  Rigid3d base_from_camera;

  Eigen::Matrix3d K() const;
};

struct Rig {
  std::vector<Camera> cameras;
  double depth_png_scale = 1000.0;  // PNG units per metre on disk
  // Index of the camera called `name`, or -1.
  int FindCamera(const std::string& name) const;
};

// One RGB-D image: BGR8 colour and CV_32F depth (metres, 0 = invalid) of the
// same size, registered to camera `camera_index` of the rig.
struct RgbdImage {
  cv::Mat color;  // CV_8UC3, BGR
  cv::Mat depth;  // CV_32FC1, metres
  int camera_index = 0;
};

// 32-bit instance ids, 0 = no label.
struct LabelMap {
  cv::Mat ids;  // CV_32SC1
};

// One tick of a rig: one image per camera plus any ground truth.
struct RigFrame {
  int64_t tick = 0;
  double timestamp_s = 0;
  std::vector<RgbdImage> images;  // one per rig camera, in rig order
  std::optional<Rigid3d> world_from_base;          // ground truth
  std::vector<std::optional<Rigid3d>> world_from_camera;  // per camera, GT
  std::vector<std::optional<LabelMap>> labels;            // per camera, GT
};

// Timestamped poses (TUM format on disk: "t tx ty tz qx qy qz qw").
struct Trajectory {
  struct Entry {
    double timestamp_s = 0;
    Rigid3d pose;  // world_from_base (or world_from_camera, see the owner)
  };
  std::vector<Entry> entries;  // timestamps strictly increasing

  // Linear translation + slerp rotation between neighbours; nullopt outside
  // [first, last], further than `max_gap_s` from both neighbours, or
  // between neighbours whose rotations differ by more than `max_turn_deg`
  // (a turn that fast is not sampled densely enough to interpolate: slerp
  // across a 180-degree turn on the spot gives either way round).
  std::optional<Rigid3d> Interpolate(double timestamp_s, double max_gap_s = 1e9,
                                     double max_turn_deg = 180.0) const;
  // Whether an entry lies within `tolerance_s` of `timestamp_s` (a pose of
  // its own, not interpolated).
  bool HasEntryAt(double timestamp_s, double tolerance_s = 1e-6) const;
};

struct InstanceInfo {
  int32_t id = 0;  // as in label maps, > 0
  std::string category;
  bool movable = true;
  cv::Vec3b color_bgr{0, 0, 0};  // display colour
  std::string status;            // "", static, moved, removed, new
};

struct InstanceTable {
  std::map<int32_t, InstanceInfo> instances;
  const InstanceInfo* Find(int32_t id) const;
};

}  // namespace rir

RIR_DECLARE_TYPE_KEY(rir::Rigid3d, "rir.Rigid3d");
RIR_DECLARE_TYPE_KEY(rir::Pose2d, "rir.Pose2d");
RIR_DECLARE_TYPE_KEY(rir::Camera, "rir.Camera");
RIR_DECLARE_TYPE_KEY(rir::Rig, "rir.Rig");
RIR_DECLARE_TYPE_KEY(rir::RgbdImage, "rir.RgbdImage");
RIR_DECLARE_TYPE_KEY(rir::LabelMap, "rir.LabelMap");
RIR_DECLARE_TYPE_KEY(rir::RigFrame, "rir.RigFrame");
RIR_DECLARE_TYPE_KEY(rir::Trajectory, "rir.Trajectory");
RIR_DECLARE_TYPE_KEY(rir::InstanceTable, "rir.InstanceTable");
