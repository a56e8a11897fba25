#include "engine/vision/calibration/frame_folder_calibration.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "engine/runtime/yaml_error.h"

namespace rir {
namespace {

std::string Where(const std::string& path, const YAML::Node& node,
                  const std::string& key) {
  const YAML::Mark mark = node.Mark();
  return path + ":" + (mark.line >= 0 ? std::to_string(mark.line + 1) : "?") +
         ": " + key;
}

// A list of exactly `n` finite numbers.
StatusOr<std::vector<double>> Numbers(const std::string& path,
                                      const YAML::Node& node,
                                      const std::string& key, size_t n) {
  if (!node.IsSequence() || node.size() != n) {
    return InvalidArgumentError(Where(path, node, key) + " must be a list of " +
                                std::to_string(n) + " numbers");
  }
  std::vector<double> out;
  for (const YAML::Node& x : node) {
    try {
      out.push_back(x.as<double>());
    } catch (const YAML::Exception&) {
      return InvalidArgumentError(Where(path, x, key) + ": '" +
                                  (x.IsScalar() ? x.Scalar() : "...") +
                                  "' is not a number");
    }
    if (!std::isfinite(out.back())) {
      return InvalidArgumentError(Where(path, x, key) + ": not finite");
    }
  }
  return out;
}

StatusOr<Eigen::Matrix3d> Intrinsics(const std::string& path,
                                     const YAML::Node& node,
                                     const std::string& key) {
  RIR_ASSIGN_OR_RETURN(std::vector<double> v, Numbers(path, node, key, 4));
  if (!(v[0] > 0 && v[1] > 0)) {
    return InvalidArgumentError(Where(path, node, key) +
                                ": focal lengths must be > 0");
  }
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = v[0];
  k(1, 1) = v[1];
  k(0, 2) = v[2];
  k(1, 2) = v[3];
  return k;
}

}  // namespace

bool FrameFolderCalibration::has_distortion() const {
  for (double d : color_distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

FrameFolderCalibration KinectV1RawCalibration(const Eigen::Matrix3d& depth_k) {
  FrameFolderCalibration c;
  c.depth_k = depth_k;
  c.color_k = Eigen::Matrix3d::Identity();
  c.color_k(0, 0) = c.color_k(1, 1) = 525.0;
  c.color_k(0, 2) = depth_k(0, 2);
  c.color_k(1, 2) = depth_k(1, 2);
  c.color_distortion = {kKinectV1LensK1, 0, 0, 0, 0};
  c.depth_distortion = {kKinectV1LensK1, 0, 0, 0, 0};
  c.color_from_depth =
      Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.025, 0, 0));
  c.poses_of_depth_camera = true;
  return c;
}

StatusOr<FrameFolderCalibration> ReadFrameFolderCalibration(
    const std::string& path, const FrameFolderCalibration& defaults) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return InvalidArgumentError(path + ": not valid YAML: " + YamlErrorText(e));
  }
  if (!root.IsMap()) {
    return InvalidArgumentError(path + ": expected a map of calibration keys");
  }
  static const std::set<std::string> kKeys = {
      "color_intrinsics", "color_distortion",   "depth_intrinsics",
      "depth_distortion", "color_from_depth_m", "poses"};
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    if (!kKeys.count(key)) {
      return InvalidArgumentError(
          Where(path, entry.first, key) +
          " is not a calibration key (color_intrinsics, color_distortion, "
          "depth_intrinsics, depth_distortion, color_from_depth_m, poses)");
    }
  }
  FrameFolderCalibration c = defaults;
  if (root["color_intrinsics"]) {
    RIR_ASSIGN_OR_RETURN(c.color_k, Intrinsics(path, root["color_intrinsics"],
                                               "color_intrinsics"));
  }
  if (root["color_distortion"]) {
    RIR_ASSIGN_OR_RETURN(
        c.color_distortion,
        Numbers(path, root["color_distortion"], "color_distortion", 5));
  }
  if (root["depth_intrinsics"]) {
    RIR_ASSIGN_OR_RETURN(c.depth_k, Intrinsics(path, root["depth_intrinsics"],
                                               "depth_intrinsics"));
  }
  if (root["depth_distortion"]) {
    RIR_ASSIGN_OR_RETURN(
        c.depth_distortion,
        Numbers(path, root["depth_distortion"], "depth_distortion", 5));
  }
  if (root["color_from_depth_m"]) {
    RIR_ASSIGN_OR_RETURN(
        std::vector<double> t,
        Numbers(path, root["color_from_depth_m"], "color_from_depth_m", 3));
    c.color_from_depth = Rigid3d(Eigen::Quaterniond::Identity(),
                                 Eigen::Vector3d(t[0], t[1], t[2]));
  }
  if (root["poses"]) {
    const std::string who = root["poses"].as<std::string>("");
    if (who != "color" && who != "depth") {
      return InvalidArgumentError(Where(path, root["poses"], "poses") + " = '" +
                                  who + "' is not color or depth");
    }
    c.poses_of_depth_camera = who == "depth";
  }
  if (c.poses_of_depth_camera && !c.depth_k) {
    return InvalidArgumentError(
        path +
        ": poses: depth needs depth_intrinsics (a separate depth camera)");
  }
  return c;
}

}  // namespace rir
