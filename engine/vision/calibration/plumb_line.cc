#include "engine/vision/calibration/plumb_line.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

namespace rir {
namespace {

// RMS distance of `points` to their total-least-squares line, and the RMS
// spread along it.
void LineFit(const std::vector<cv::Point2f>& points, double* rms_across,
             double* rms_along) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const cv::Point2f& p : points) mean += Eigen::Vector2d(p.x, p.y);
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const cv::Point2f& p : points) {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - mean;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(points.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  *rms_across = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  *rms_along = std::sqrt(std::max(0.0, eig.eigenvalues()(1)));
}

}  // namespace

Status PlumbLineOptions::Check() const {
  if (!(canny_low >= 0 && canny_high >= canny_low)) {
    return InvalidArgumentError(
        "PlumbLineOptions: canny_high = " + std::to_string(canny_high) +
        ", must be >= canny_low >= 0");
  }
  if (piece_px < 20) {
    return InvalidArgumentError("PlumbLineOptions: piece_px = " +
                                std::to_string(piece_px) + ", must be >= 20");
  }
  if (!(max_straight_rms_px > 0)) {
    return InvalidArgumentError("PlumbLineOptions: max_straight_rms_px = " +
                                std::to_string(max_straight_rms_px) +
                                ", must be > 0");
  }
  return Status::Ok();
}

StatusOr<PlumbLineScan> ScanPlumbLine(const std::vector<cv::Mat>& gray_images,
                                      const Camera& camera,
                                      const std::vector<double>& k1_candidates,
                                      const PlumbLineOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  if (k1_candidates.empty()) {
    return InvalidArgumentError("ScanPlumbLine: no k1 candidates");
  }
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0,
                      1);
  PlumbLineScan scan;
  scan.k1 = k1_candidates;
  scan.mean_rms_px.assign(k1_candidates.size(), 0.0);
  for (size_t i = 0; i < gray_images.size(); ++i) {
    const cv::Mat& gray = gray_images[i];
    if (gray.type() != CV_8UC1 || gray.cols != camera.width ||
        gray.rows != camera.height) {
      return InvalidArgumentError(
          "ScanPlumbLine: image " + std::to_string(i) + " is " +
          std::to_string(gray.cols) + "x" + std::to_string(gray.rows) +
          " of OpenCV type " + std::to_string(gray.type()) + ", expected " +
          std::to_string(camera.width) + "x" + std::to_string(camera.height) +
          " CV_8UC1 (camera '" + camera.name + "')");
    }
    cv::Mat edges;
    cv::Canny(gray, edges, options.canny_low, options.canny_high);
    std::vector<std::vector<cv::Point>> chains;
    cv::findContours(edges, chains, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
    for (const std::vector<cv::Point>& chain : chains) {
      // A contour of a one-pixel edge runs out along it and back: keep the
      // outward half so that each edge pixel is used once.
      const size_t half = chain.size() / 2 + 1;
      for (size_t start = 0; start + options.piece_px <= half;
           start += options.piece_px) {
        std::vector<cv::Point2f> piece;
        double max_radius = 0;
        for (int j = 0; j < options.piece_px; ++j) {
          const cv::Point& p = chain[start + j];
          piece.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
          max_radius =
              std::max(max_radius, std::hypot((p.x - camera.cx) / camera.fx,
                                              (p.y - camera.cy) / camera.fy));
        }
        if (max_radius < options.min_radius) continue;
        std::vector<double> rms(k1_candidates.size());
        double best = std::numeric_limits<double>::infinity(), along = 0;
        for (size_t c = 0; c < k1_candidates.size(); ++c) {
          std::vector<cv::Point2f> undistorted;
          cv::undistortPoints(piece, undistorted, k,
                              std::vector<double>{k1_candidates[c], 0, 0, 0, 0},
                              cv::noArray(), k);
          LineFit(undistorted, &rms[c], &along);
          best = std::min(best, rms[c]);
        }
        // Straight under some candidate and long, not a compact blob (a
        // uniform segment of length L has an RMS spread of L / sqrt(12)).
        if (best > options.max_straight_rms_px ||
            along < 0.6 * options.piece_px / std::sqrt(12.0)) {
          continue;
        }
        ++scan.pieces;
        for (size_t c = 0; c < rms.size(); ++c) scan.mean_rms_px[c] += rms[c];
      }
    }
  }
  if (scan.pieces == 0) {
    return InvalidArgumentError("ScanPlumbLine: no straight edge piece of " +
                                std::to_string(options.piece_px) +
                                " px beyond radius " +
                                std::to_string(options.min_radius) + " in " +
                                std::to_string(gray_images.size()) + " images");
  }
  size_t best = 0;
  for (size_t c = 0; c < scan.mean_rms_px.size(); ++c) {
    scan.mean_rms_px[c] /= scan.pieces;
    if (scan.mean_rms_px[c] < scan.mean_rms_px[best]) best = c;
  }
  scan.best_k1 = k1_candidates[best];
  return scan;
}

}  // namespace rir
