#include "engine/vision/geometry/depth_registration.h"

#include <string>

#include "engine/vision/geometry/warp.h"

namespace rir {

StatusOr<cv::Mat> RegisterDepthToColor(const Camera& depth_camera,
                                       const cv::Mat& depth_m,
                                       const Camera& color_camera,
                                       const Rigid3d& color_from_depth) {
  if (depth_m.type() != CV_32FC1 || depth_m.cols != depth_camera.width ||
      depth_m.rows != depth_camera.height) {
    return InvalidArgumentError(
        "RegisterDepthToColor: depth image is " + std::to_string(depth_m.cols) +
        "x" + std::to_string(depth_m.rows) + " of OpenCV type " +
        std::to_string(depth_m.type()) + ", expected " +
        std::to_string(depth_camera.width) + "x" +
        std::to_string(depth_camera.height) + " CV_32FC1 (camera '" +
        depth_camera.name + "')");
  }
  // The warp of the depth view into the colour camera, with the depth
  // camera as the world frame.
  WarpResult warped;
  RIR_RETURN_IF_ERROR(
      WarpView(depth_camera, Rigid3d(), depth_m, cv::Mat(), cv::Mat(),
               color_camera, color_from_depth.Inverse(), WarpOptions(), &warped)
          .WithContext("RegisterDepthToColor"));
  return warped.depth_m;
}

}  // namespace rir
