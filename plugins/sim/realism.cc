#include "plugins/sim/realism.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "engine/vision/features/sift.h"
#include "engine/vision/io/dataset.h"
#include "engine/vision/io/image_io.h"
#include "engine/vision/io/trajectory_io.h"

namespace rir::sim {
namespace {

Status CheckImage(const Camera& camera, const cv::Mat& img, int type,
                  const char* kind, const std::string& what) {
  if (img.type() != type || img.cols != camera.width ||
      img.rows != camera.height) {
    std::ostringstream m;
    m << what << ": " << kind << " image is " << img.cols << "x" << img.rows
      << " type " << img.type() << ", expected " << camera.width << "x"
      << camera.height << " type " << type;
    return InvalidArgumentError(m.str());
  }
  return Status::Ok();
}

}  // namespace

Status RealismOptions::Check() const {
  if (patch_px < 3) {
    return InvalidArgumentError(
        "Invalid RealismOptions. patch_px = " + std::to_string(patch_px) +
        ". Violated constraint: patch_px >= 3");
  }
  if (!(max_relative_range > 0)) {
    return InvalidArgumentError(
        "Invalid RealismOptions. max_relative_range = " +
        std::to_string(max_relative_range) +
        ". Violated constraint: max_relative_range > 0");
  }
  if (bin_edges_m.size() < 2 ||
      !std::is_sorted(bin_edges_m.begin(), bin_edges_m.end()) ||
      std::adjacent_find(bin_edges_m.begin(), bin_edges_m.end()) !=
          bin_edges_m.end()) {
    return InvalidArgumentError(
        "Invalid RealismOptions. bin_edges_m: need >= 2 strictly increasing "
        "edges");
  }
  return Status::Ok();
}

double Median(std::vector<double> values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  if (values.size() % 2 == 1) return values[mid];
  const double upper = values[mid];
  return (upper + *std::max_element(values.begin(), values.begin() + mid)) / 2;
}

bool PatchResidual(const Camera& camera, const cv::Mat& depth_m, int x0, int y0,
                   const RealismOptions& options, double* residual_m,
                   double* mean_depth_m) {
  const int n = options.patch_px;
  if (x0 < 0 || y0 < 0 || x0 + n > depth_m.cols || y0 + n > depth_m.rows)
    return false;
  double zmin = std::numeric_limits<double>::infinity(), zmax = 0, zsum = 0;
  for (int y = y0; y < y0 + n; ++y) {
    const float* row = depth_m.ptr<float>(y);
    for (int x = x0; x < x0 + n; ++x) {
      const float z = row[x];
      if (!(z > 0) || !std::isfinite(z)) return false;
      zmin = std::min<double>(zmin, z);
      zmax = std::max<double>(zmax, z);
      zsum += z;
    }
  }
  const double mean_z = zsum / (n * n);
  if (zmax - zmin > options.max_relative_range * mean_z) return false;
  // Centred second moments of the back-projected points (doubles: the
  // residuals are millimetres on metre coordinates).
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  for (int y = y0; y < y0 + n; ++y) {
    const float* row = depth_m.ptr<float>(y);
    for (int x = x0; x < x0 + n; ++x) {
      const double z = row[x];
      const Eigen::Vector3d p((x - camera.cx) / camera.fx * z,
                              (y - camera.cy) / camera.fy * z, z);
      sum += p;
      outer += p * p.transpose();
    }
  }
  const double count = n * n;
  const Eigen::Vector3d mean = sum / count;
  const Eigen::Matrix3d cov = outer / count - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // The smallest eigenvalue is the mean squared distance to the best plane.
  *residual_m = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  *mean_depth_m = mean_z;
  return true;
}

RealismStats::RealismStats(RealismOptions options)
    : options_(std::move(options)),
      residuals_(std::max<size_t>(options_.bin_edges_m.size(), 1) - 1) {}

Status RealismStats::AddDepth(const Camera& camera, const cv::Mat& depth_m,
                              const std::string& what) {
  RIR_RETURN_IF_ERROR(options_.Check());
  RIR_RETURN_IF_ERROR(CheckImage(camera, depth_m, CV_32FC1, "depth", what));
  const int invalid = depth_m.total() - cv::countNonZero(depth_m > 0);
  invalid_fraction_.push_back(static_cast<double>(invalid) / depth_m.total());
  const int n = options_.patch_px;
  const std::vector<double>& edges = options_.bin_edges_m;
  for (int y = 0; y + n <= depth_m.rows; y += n) {
    for (int x = 0; x + n <= depth_m.cols; x += n) {
      double residual = 0, z = 0;
      if (!PatchResidual(camera, depth_m, x, y, options_, &residual, &z))
        continue;
      const auto it = std::upper_bound(edges.begin(), edges.end(), z);
      if (it == edges.begin() || it == edges.end()) continue;
      residuals_[it - edges.begin() - 1].push_back(residual);
    }
  }
  return Status::Ok();
}

Status RealismStats::Add(const Camera& camera, const cv::Mat& color,
                         const cv::Mat& depth_m, const std::string& what) {
  RIR_RETURN_IF_ERROR(AddDepth(camera, depth_m, what));
  if (color.empty()) return Status::Ok();
  return CountSift(camera, color, depth_m, what);
}

Status RealismStats::AddColor(const Camera& camera, const cv::Mat& color,
                              const std::string& what) {
  RIR_RETURN_IF_ERROR(options_.Check());
  // Keypoints are counted whether or not they have depth.
  return CountSift(camera, color,
                   cv::Mat::zeros(camera.height, camera.width, CV_32FC1), what);
}

Status RealismStats::CountSift(const Camera& camera, const cv::Mat& color,
                               const cv::Mat& depth_m,
                               const std::string& what) {
  RIR_RETURN_IF_ERROR(CheckImage(camera, color, CV_8UC3, "colour", what));
  SiftOptions sift;
  sift.max_features = 0;  // count every keypoint
  sift.detect_on_valid_depth_only = false;
  sift.contrast_threshold = options_.sift_contrast_threshold;
  RIR_ASSIGN_OR_RETURN(const LiftedFeatures f,
                       ExtractLiftedSift(camera, color, depth_m, sift));
  sift_counts_.push_back(f.num_detected);
  return Status::Ok();
}

Status AddSensorDepth(const std::string& folder, RealismStats* stats) {
  RIR_ASSIGN_OR_RETURN(const std::string intrinsics,
                       FrameFolderIntrinsicsPath(folder));
  RIR_ASSIGN_OR_RETURN(const Eigen::MatrixXd k,
                       ReadMatrixFile(intrinsics, 3, 3));
  const std::vector<NumberedFile> files =
      ListNumberedFiles(folder, "frame-", ".depth.png");
  if (files.empty()) {
    return NotFoundError(folder + ": no frame-NNNNNN.depth.png files");
  }
  for (const NumberedFile& f : files) {
    RIR_ASSIGN_OR_RETURN(const cv::Mat depth_m,
                         ReadDepthImage(f.path, 1000.0, {}, 65535));
    const Camera cam =
        OneCameraRig(k, depth_m.cols, depth_m.rows, 1000.0).cameras[0];
    RIR_RETURN_IF_ERROR(stats->AddDepth(cam, depth_m, f.path));
  }
  return Status::Ok();
}

void RealismStats::Merge(const RealismStats& other) {
  sift_counts_.insert(sift_counts_.end(), other.sift_counts_.begin(),
                      other.sift_counts_.end());
  invalid_fraction_.insert(invalid_fraction_.end(),
                           other.invalid_fraction_.begin(),
                           other.invalid_fraction_.end());
  for (size_t b = 0; b < residuals_.size() && b < other.residuals_.size();
       ++b) {
    residuals_[b].insert(residuals_[b].end(), other.residuals_[b].begin(),
                         other.residuals_[b].end());
  }
}

}  // namespace rir::sim
