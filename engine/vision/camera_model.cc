#include "engine/vision/camera_model.h"

#include <cmath>
#include <limits>
#include <string>

namespace rir {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

bool ValidDepth(float d) { return d > 0.0f && std::isfinite(d); }

std::string SizeString(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

Status CheckDepthImage(const Camera& camera, const cv::Mat& depth_m,
                       const char* what) {
  if (depth_m.empty()) {
    return InvalidArgumentError(std::string(what) + " image for camera '" +
                                camera.name + "' is empty");
  }
  if (depth_m.type() != CV_32FC1) {
    return InvalidArgumentError(std::string(what) + " image for camera '" +
                                camera.name + "' has OpenCV type " +
                                std::to_string(depth_m.type()) +
                                ", expected CV_32FC1 (float metres)");
  }
  if (depth_m.cols != camera.width || depth_m.rows != camera.height) {
    return InvalidArgumentError(std::string(what) + " image is " +
                                SizeString(depth_m.cols, depth_m.rows) +
                                " but camera '" + camera.name + "' is " +
                                SizeString(camera.width, camera.height));
  }
  return Status::Ok();
}

StatusOr<cv::Mat> DepthToPointCloud(const Camera& camera,
                                    const cv::Mat& depth_m) {
  RIR_RETURN_IF_ERROR(CheckDepthImage(camera, depth_m));
  cv::Mat cloud(depth_m.size(), CV_32FC3);
  const float inv_fx = static_cast<float>(1.0 / camera.fx);
  const float inv_fy = static_cast<float>(1.0 / camera.fy);
  const float cx = static_cast<float>(camera.cx);
  const float cy = static_cast<float>(camera.cy);
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* d_row = depth_m.ptr<float>(v);
    cv::Vec3f* p_row = cloud.ptr<cv::Vec3f>(v);
    const float y_over_z = (static_cast<float>(v) - cy) * inv_fy;
    for (int u = 0; u < depth_m.cols; ++u) {
      const float d = d_row[u];
      if (!ValidDepth(d)) {
        p_row[u] = cv::Vec3f(kNaN, kNaN, kNaN);
        continue;
      }
      p_row[u] =
          cv::Vec3f((static_cast<float>(u) - cx) * inv_fx * d, y_over_z * d, d);
    }
  }
  return cloud;
}

Status NormalOptions::Check() const {
  if (radius_px < 1) {
    return InvalidArgumentError(
        "Invalid NormalOptions. radius_px = " + std::to_string(radius_px) +
        ". Violated constraint: radius_px >= 1");
  }
  if (!(max_relative_depth_jump > 0.0)) {
    return InvalidArgumentError(
        "Invalid NormalOptions. max_relative_depth_jump = " +
        std::to_string(max_relative_depth_jump) +
        ". Violated constraint: max_relative_depth_jump > 0");
  }
  return Status::Ok();
}

StatusOr<cv::Mat> NormalsFromDepth(const Camera& camera, const cv::Mat& depth_m,
                                   const NormalOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  RIR_ASSIGN_OR_RETURN(cv::Mat cloud, DepthToPointCloud(camera, depth_m));
  const int r = options.radius_px;
  const float jump = static_cast<float>(options.max_relative_depth_jump);
  cv::Mat normals(depth_m.size(), CV_32FC3, cv::Scalar(kNaN, kNaN, kNaN));
  for (int v = r; v < depth_m.rows - r; ++v) {
    const cv::Vec3f* row = cloud.ptr<cv::Vec3f>(v);
    const cv::Vec3f* up = cloud.ptr<cv::Vec3f>(v - r);
    const cv::Vec3f* down = cloud.ptr<cv::Vec3f>(v + r);
    cv::Vec3f* n_row = normals.ptr<cv::Vec3f>(v);
    for (int u = r; u < depth_m.cols - r; ++u) {
      const float z = row[u][2];
      if (!(z > 0.0f)) continue;  // NaN or invalid
      const cv::Vec3f& left = row[u - r];
      const cv::Vec3f& right = row[u + r];
      const cv::Vec3f& top = up[u];
      const cv::Vec3f& bottom = down[u];
      const float max_dz = jump * z;
      // NaN comparisons are false, so invalid neighbours fail these tests.
      if (!(std::abs(left[2] - z) <= max_dz) ||
          !(std::abs(right[2] - z) <= max_dz) ||
          !(std::abs(top[2] - z) <= max_dz) ||
          !(std::abs(bottom[2] - z) <= max_dz)) {
        continue;
      }
      const cv::Vec3f du = right - left;
      const cv::Vec3f dv = bottom - top;
      cv::Vec3f n = du.cross(dv);
      const float norm = static_cast<float>(cv::norm(n));
      if (!(norm > 0.0f)) continue;
      n *= 1.0f / norm;
      if (n.dot(row[u]) > 0.0f) n = -n;
      n_row[u] = n;
    }
  }
  return normals;
}

}  // namespace rir
