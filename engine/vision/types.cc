#include "engine/vision/types.h"

#include <algorithm>
#include <cmath>

namespace rir {

Rigid3d Rigid3d::FromMatrix(const Eigen::Matrix4d& m) {
  // Re-orthonormalise: pose files carry a few digits only.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(
      m.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  return Rigid3d(Eigen::Quaterniond(r), m.topRightCorner<3, 1>());
}

Eigen::Matrix4d Rigid3d::ToMatrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Isometry3d Rigid3d::ToIsometry() const {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = rotation.toRotationMatrix();
  iso.translation() = translation;
  return iso;
}

Rigid3d Rigid3d::Inverse() const {
  const Eigen::Quaterniond inv = rotation.conjugate();
  return Rigid3d(inv, -(inv * translation));
}

Rigid3d Rigid3d::operator*(const Rigid3d& b_from_a) const {
  return Rigid3d(rotation * b_from_a.rotation,
                 rotation * b_from_a.translation + translation);
}

double RotationDistanceDeg(const Rigid3d& a, const Rigid3d& b) {
  return a.rotation.angularDistance(b.rotation) * 180.0 / M_PI;
}

Rigid3d Pose2d::ToRigid3d(double height_m) const {
  return Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(x_m, y_m, height_m));
}

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

int Rig::FindCamera(const std::string& name) const {
  for (size_t i = 0; i < cameras.size(); ++i) {
    if (cameras[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::optional<Rigid3d> Trajectory::Interpolate(double t, double max_gap_s,
                                               double max_turn_deg) const {
  if (entries.empty()) return std::nullopt;
  if (t < entries.front().timestamp_s || t > entries.back().timestamp_s) {
    return std::nullopt;
  }
  auto it = std::lower_bound(
      entries.begin(), entries.end(), t,
      [](const Entry& e, double value) { return e.timestamp_s < value; });
  if (it->timestamp_s == t) return it->pose;
  const Entry& hi = *it;
  const Entry& lo = *(it - 1);
  if (t - lo.timestamp_s > max_gap_s && hi.timestamp_s - t > max_gap_s) {
    return std::nullopt;
  }
  if (max_turn_deg < 180.0 &&
      RotationDistanceDeg(lo.pose, hi.pose) > max_turn_deg) {
    return std::nullopt;
  }
  const double a = (t - lo.timestamp_s) / (hi.timestamp_s - lo.timestamp_s);
  return Rigid3d(lo.pose.rotation.slerp(a, hi.pose.rotation),
                 (1 - a) * lo.pose.translation + a * hi.pose.translation);
}

bool Trajectory::HasEntryAt(double t, double tolerance_s) const {
  auto it = std::lower_bound(
      entries.begin(), entries.end(), t - tolerance_s,
      [](const Entry& e, double value) { return e.timestamp_s < value; });
  return it != entries.end() && it->timestamp_s <= t + tolerance_s;
}

const InstanceInfo* InstanceTable::Find(int32_t id) const {
  auto it = instances.find(id);
  return it == instances.end() ? nullptr : &it->second;
}

}  // namespace rir
