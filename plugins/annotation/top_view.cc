#include "plugins/annotation/top_view.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "engine/vision/io/image_io.h"

namespace rir::annotation {

Status WriteTopView(const FrameViews& views, const std::vector<size_t>& picked,
                    const std::vector<Eigen::Vector3d>& centres,
                    const std::vector<uint8_t>& seen, const std::string& path) {
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  auto grow = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p.head<2>());
    hi = hi.cwiseMax(p.head<2>());
  };
  for (const Eigen::Vector3d& c : centres) grow(c);
  for (const View& v : views.views) grow(v.world_from_camera.translation);
  if (!(hi.x() >= lo.x())) {
    return FailedPreconditionError("top view: nothing to draw");
  }
  const double margin_m = 0.1;
  lo -= Eigen::Vector2d(margin_m, margin_m);
  hi += Eigen::Vector2d(margin_m, margin_m);
  const double extent_m = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double px_per_m = 1000.0 / extent_m;
  const int width = std::max(1, static_cast<int>((hi.x() - lo.x()) * px_per_m));
  const int height =
      std::max(1, static_cast<int>((hi.y() - lo.y()) * px_per_m));
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  auto pixel = [&](const Eigen::Vector3d& p) {
    return cv::Point(static_cast<int>((p.x() - lo.x()) * px_per_m),
                     static_cast<int>((hi.y() - p.y()) * px_per_m));
  };
  // Unseen voxels last, so that gaps in coverage stay visible.
  for (int pass = 1; pass >= 0; --pass) {
    for (size_t i = 0; i < centres.size(); ++i) {
      if (seen[i] != pass) continue;
      const cv::Scalar colour =
          pass ? cv::Scalar(80, 180, 80) : cv::Scalar(40, 40, 220);
      cv::circle(image, pixel(centres[i]), 1, colour, cv::FILLED);
    }
  }
  std::vector<cv::Point> trajectory;
  for (const View& v : views.views) {
    if (v.key.camera == 0) {
      trajectory.push_back(pixel(v.world_from_camera.translation));
    }
  }
  if (trajectory.size() >= 2) {
    cv::polylines(image, trajectory, false, cv::Scalar(120, 120, 120), 1,
                  cv::LINE_AA);
  }
  for (size_t i : picked) {
    const View& v = views.views[i];
    const Eigen::Vector3d c = v.world_from_camera.translation;
    Eigen::Vector3d ahead = c + v.world_from_camera.rotation *
                                    Eigen::Vector3d(0, 0, 0.03 * extent_m);
    cv::line(image, pixel(c), pixel(ahead), cv::Scalar(200, 60, 0), 2,
             cv::LINE_AA);
    cv::circle(image, pixel(c), 4, cv::Scalar(200, 60, 0), cv::FILLED,
               cv::LINE_AA);
  }
  Status status = WriteColorImage(path, image);
  return status.ok() ? status : status.WithContext("top view");
}

}  // namespace rir::annotation
