#include "engine/vision/calibration/edge_registration.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "engine/vision/io/dataset.h"

namespace rir {

Status EdgeRegistrationOptions::Check() const {
  auto bad = [](const std::string& field, double value, const char* want) {
    return InvalidArgumentError("EdgeRegistrationOptions: " + field + " = " +
                                std::to_string(value) + ", " + want);
  };
  if (!(canny_low >= 0 && canny_high >= canny_low)) {
    return bad("canny_high", canny_high, "must be >= canny_low >= 0");
  }
  if (!(depth_step_ratio > 0)) {
    return bad("depth_step_ratio", depth_step_ratio, "must be > 0");
  }
  if (!(max_distance_px > 0)) {
    return bad("max_distance_px", max_distance_px, "must be > 0");
  }
  if (!(periphery_radius > 0)) {
    return bad("periphery_radius", periphery_radius, "must be > 0");
  }
  if (border_px < 1) return bad("border_px", border_px, "must be >= 1");
  return Status::Ok();
}

double EdgeRegistrationZone::mean_px() const {
  return matched > 0 ? sum_distance_px / matched
                     : std::numeric_limits<double>::quiet_NaN();
}

double EdgeRegistrationZone::mean_radial_px() const {
  return matched > 0 ? sum_radial_px / matched
                     : std::numeric_limits<double>::quiet_NaN();
}

double EdgeRegistrationZone::matched_fraction() const {
  const int64_t all = matched + unmatched;
  return all > 0 ? static_cast<double>(matched) / all : 0.0;
}

void EdgeRegistrationZone::Add(const EdgeRegistrationZone& other) {
  matched += other.matched;
  unmatched += other.unmatched;
  sum_distance_px += other.sum_distance_px;
  sum_radial_px += other.sum_radial_px;
}

void EdgeRegistration::Add(const EdgeRegistration& other) {
  centre.Add(other.centre);
  periphery.Add(other.periphery);
  images += other.images;
}

StatusOr<EdgeRegistration> MeasureEdgeRegistration(
    const Camera& camera, const RgbdImage& image,
    const EdgeRegistrationOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  const cv::Size size(camera.width, camera.height);
  if (image.color.type() != CV_8UC3 || image.color.size() != size ||
      image.depth.type() != CV_32FC1 || image.depth.size() != size) {
    return InvalidArgumentError(
        "MeasureEdgeRegistration: camera '" + camera.name + "' is " +
        std::to_string(size.width) + "x" + std::to_string(size.height) +
        ", the image has colour " + std::to_string(image.color.cols) + "x" +
        std::to_string(image.color.rows) + " (OpenCV type " +
        std::to_string(image.color.type()) + ", want CV_8UC3) and depth " +
        std::to_string(image.depth.cols) + "x" +
        std::to_string(image.depth.rows) + " (type " +
        std::to_string(image.depth.type()) + ", want CV_32FC1)");
  }
  cv::Mat gray, edges;
  cv::cvtColor(image.color, gray, cv::COLOR_BGR2GRAY);
  cv::Canny(gray, edges, options.canny_low, options.canny_high);
  // Distance to, and label of, the nearest colour edge pixel; the label's
  // position is read back at the edge pixels themselves, so no assumption
  // about OpenCV's label order is needed.
  cv::Mat distance, labels;
  cv::distanceTransform(edges == 0, distance, labels, cv::DIST_L2,
                        cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<cv::Point> edge_at;
  for (int v = 0; v < edges.rows; ++v) {
    for (int u = 0; u < edges.cols; ++u) {
      if (edges.at<uint8_t>(v, u) == 0) continue;
      const int label = labels.at<int>(v, u);
      if (label >= static_cast<int>(edge_at.size())) {
        edge_at.resize(label + 1, cv::Point(-1, -1));
      }
      edge_at[label] = cv::Point(u, v);
    }
  }
  EdgeRegistration out;
  out.images = 1;
  const cv::Mat& d = image.depth;
  const int b = options.border_px;
  const float step = static_cast<float>(1.0 + options.depth_step_ratio);
  for (int v = b; v < d.rows - b; ++v) {
    for (int u = b; u < d.cols - b; ++u) {
      const float z = d.at<float>(v, u);
      if (!(z > 0)) continue;
      bool near_side = false;
      for (const cv::Point& n : {cv::Point(1, 0), cv::Point(-1, 0),
                                 cv::Point(0, 1), cv::Point(0, -1)}) {
        const float zn = d.at<float>(v + n.y, u + n.x);
        near_side |= zn > 0 && zn > z * step;
      }
      if (!near_side) continue;
      const double x = (u - camera.cx) / camera.fx;
      const double y = (v - camera.cy) / camera.fy;
      EdgeRegistrationZone& zone = std::hypot(x, y) > options.periphery_radius
                                       ? out.periphery
                                       : out.centre;
      const float dist = distance.at<float>(v, u);
      const int label = labels.at<int>(v, u);
      if (!(dist <= options.max_distance_px) || label <= 0 ||
          label >= static_cast<int>(edge_at.size()) || edge_at[label].x < 0) {
        ++zone.unmatched;
        continue;
      }
      ++zone.matched;
      zone.sum_distance_px += dist;
      const double ru = u - camera.cx, rv = v - camera.cy;
      const double r = std::hypot(ru, rv);
      if (r > 0) {
        zone.sum_radial_px +=
            ((u - edge_at[label].x) * ru + (v - edge_at[label].y) * rv) / r;
      }
    }
  }
  return out;
}

StatusOr<EdgeRegistration> MeasureDatasetEdgeRegistration(
    const std::string& path, int stride,
    const EdgeRegistrationOptions& options) {
  if (stride < 1) {
    return InvalidArgumentError(path + ": edge registration stride " +
                                std::to_string(stride) + " must be >= 1");
  }
  RIR_RETURN_IF_ERROR(options.Check());
  RIR_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                       OpenDataset(path, {}));
  EdgeRegistration total;
  for (int64_t n = 0; n < reader->num_frames(); n += stride) {
    RIR_ASSIGN_OR_RETURN(RigFrame frame, reader->ReadFrame(n));
    for (const RgbdImage& image : frame.images) {
      const Camera& camera = reader->rig().cameras.at(image.camera_index);
      StatusOr<EdgeRegistration> e =
          MeasureEdgeRegistration(camera, image, options);
      if (!e.ok()) {
        return InvalidArgumentError(path + ": frame " + std::to_string(n) +
                                    ": " + e.status().ToString());
      }
      total.Add(*e);
    }
  }
  return total;
}

}  // namespace rir
