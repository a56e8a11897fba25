#pragma once
// Pinhole projection with a rir::Camera, depth image -> organised point
// cloud, and normals from a depth image.
//
// Pixel convention (OpenCV): the centre of pixel (column u, row v) is at
// integer coordinates (u, v); the image covers [-0.5, width - 0.5) x
// [-0.5, height - 0.5). Projection of a point p = (x, y, z) in the camera
// optical frame (z forward, x right, y down), z > 0:
//   u = fx * x / z + cx,   v = fy * y / z + cy.
// Depth is the z coordinate (not the ray length), in metres, 0 = invalid.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "engine/runtime/status.h"
#include "engine/vision/types.h"

namespace rir {

// The point at pixel (u_px, v_px) with depth (z) depth_m, in the camera frame.
inline Eigen::Vector3d BackProject(const Camera& camera, double u_px,
                                   double v_px, double depth_m) {
  return Eigen::Vector3d((u_px - camera.cx) / camera.fx * depth_m,
                         (v_px - camera.cy) / camera.fy * depth_m, depth_m);
}

// Projects p_camera (camera frame) to pixel coordinates. Returns false (and
// leaves uv_px untouched) when the point is not in front of the camera
// (z <= 0); it does not check the image bounds (see IsInImage).
inline bool Project(const Camera& camera, const Eigen::Vector3d& p_camera,
                    Eigen::Vector2d* uv_px) {
  if (!(p_camera.z() > 0.0)) return false;
  const double inv_z = 1.0 / p_camera.z();
  *uv_px = Eigen::Vector2d(camera.fx * p_camera.x() * inv_z + camera.cx,
                           camera.fy * p_camera.y() * inv_z + camera.cy);
  return true;
}

// True when the pixel coordinates fall on the image (nearest pixel exists).
inline bool IsInImage(const Camera& camera, const Eigen::Vector2d& uv_px) {
  return uv_px.x() >= -0.5 && uv_px.y() >= -0.5 &&
         uv_px.x() < camera.width - 0.5 && uv_px.y() < camera.height - 0.5;
}

// OK when `depth_m` is a CV_32FC1 image of the camera's size; otherwise an
// InvalidArgument error naming `what`, the camera and the mismatch.
Status CheckDepthImage(const Camera& camera, const cv::Mat& depth_m,
                       const char* what = "depth");

// Organised point cloud of a depth image: CV_32FC3, same size, (x, y, z) in
// metres in the camera frame; (NaN, NaN, NaN) where the depth is invalid
// (0, negative, NaN or infinite).
StatusOr<cv::Mat> DepthToPointCloud(const Camera& camera,
                                    const cv::Mat& depth_m);

struct NormalOptions {
  // Neighbours within this many pixels on each side are used for the
  // tangent vectors (central differences over 2 * radius_px pixels).
  int radius_px = 2;
  // A neighbour whose depth differs from the centre depth by more than this
  // fraction of the centre depth is across a discontinuity; such a pixel
  // gets no normal rather than a normal smeared over two surfaces.
  double max_relative_depth_jump = 0.05;

  Status Check() const;
};

// Unit surface normals from a depth image: CV_32FC3, same size, in the
// camera frame, oriented towards the camera (n . p < 0). A pixel gets a
// normal when it and its four neighbours at +-radius_px along rows and
// columns have valid depth without a discontinuity; otherwise (NaN, NaN, NaN).
StatusOr<cv::Mat> NormalsFromDepth(const Camera& camera, const cv::Mat& depth_m,
                                   const NormalOptions& options = {});

}  // namespace rir
