#include "engine/vision/features/sift.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>

#include "engine/vision/camera_model.h"

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace rir {
namespace {

template <typename T>
Status Violated(const char* options, const char* field, T value,
                const char* rule) {
  std::ostringstream m;
  m << "Invalid " << options << ". " << field << " = " << value
    << ". Violated constraint: " << rule;
  return InvalidArgumentError(m.str());
}

// Depth at the keypoint, or 0 when missing or on a depth edge. The 3x3
// pixels around the nearest one must agree within max_spread (relative);
// with `bilinear` the depth is then interpolated at the sub-pixel position
// from the 2x2 pixels around it (all valid, by the spread test), because a
// keypoint is localised to a fraction of a pixel and on a slanted surface the
// nearest pixel's depth is off by up to half a pixel's slope.
float ReliableDepth(const cv::Mat& depth_m, const cv::Point2f& pt,
                    float max_spread, bool bilinear) {
  const int u = static_cast<int>(std::lround(pt.x));
  const int v = static_cast<int>(std::lround(pt.y));
  if (u < 0 || v < 0 || u >= depth_m.cols || v >= depth_m.rows) return 0.0f;
  const float d = depth_m.at<float>(v, u);
  if (!(d > 0.0f) || !std::isfinite(d)) return 0.0f;
  for (int y = std::max(0, v - 1); y <= std::min(depth_m.rows - 1, v + 1);
       ++y) {
    const float* row = depth_m.ptr<float>(y);
    for (int x = std::max(0, u - 1); x <= std::min(depth_m.cols - 1, u + 1);
         ++x) {
      if (row[x] > 0.0f && std::abs(row[x] - d) > max_spread * d) return 0.0f;
    }
  }
  if (!bilinear) return d;
  const int u0 = static_cast<int>(std::floor(pt.x));
  const int v0 = static_cast<int>(std::floor(pt.y));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= depth_m.cols || v0 + 1 >= depth_m.rows) {
    return d;
  }
  const float a = pt.x - static_cast<float>(u0);
  const float b = pt.y - static_cast<float>(v0);
  const float d00 = depth_m.at<float>(v0, u0);
  const float d01 = depth_m.at<float>(v0, u0 + 1);
  const float d10 = depth_m.at<float>(v0 + 1, u0);
  const float d11 = depth_m.at<float>(v0 + 1, u0 + 1);
  // The 2x2 block lies inside the checked 3x3, but a pixel may be invalid.
  if (!(d00 > 0.0f && d01 > 0.0f && d10 > 0.0f && d11 > 0.0f)) return d;
  return (1 - b) * ((1 - a) * d00 + a * d01) + b * ((1 - a) * d10 + a * d11);
}

// k = 2 approximate nearest neighbours of each query row (k = 1 for the
// reverse check), by cv::FlannBasedMatcher (4 kd-trees, 32 checks).
void FlannKnnMatch(const cv::Mat& query, const cv::Mat& train, int k,
                   std::vector<std::vector<cv::DMatch>>* matches) {
  cv::FlannBasedMatcher matcher;
  matcher.knnMatch(DescriptorsAsFloat(query), DescriptorsAsFloat(train),
                   *matches, k);
}

// Exact 2-NN of every query row and 1-NN of every train row from one
// distance matrix. cv::batchDistance computes each entry with the same
// kernel cv::BFMatcher uses, and the scans keep the first index on ties as
// BFMatcher's insertion does, so the result equals two knnMatch passes.
void BruteForceKnn(const cv::Mat& query, const cv::Mat& train,
                   std::vector<std::vector<cv::DMatch>>* forward,
                   std::vector<int>* reverse_best) {
  thread_local cv::Mat dist;  // reused: 4 MB for 1000 x 1000
  // On CV_32F: OpenCV's CV_8U kernel is 4x slower (sift_bench), and the
  // float sums of squares of integers 0..255 are exact, so the distances
  // are the same either way.
  cv::batchDistance(DescriptorsAsFloat(query), DescriptorsAsFloat(train), dist,
                    CV_32F, cv::noArray(), cv::NORM_L2);
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> column_best(train.rows, inf);
  reverse_best->assign(train.rows, -1);
  forward->assign(query.rows, {});
  for (int i = 0; i < query.rows; ++i) {
    const float* row = dist.ptr<float>(i);
    float d0 = inf, d1 = inf;
    int j0 = -1, j1 = -1;
    for (int j = 0; j < train.rows; ++j) {
      const float d = row[j];
      if (d < d0) {
        d1 = d0;
        j1 = j0;
        d0 = d;
        j0 = j;
      } else if (d < d1) {
        d1 = d;
        j1 = j;
      }
      if (d < column_best[j]) {
        column_best[j] = d;
        (*reverse_best)[j] = i;
      }
    }
    std::vector<cv::DMatch>& knn = (*forward)[i];
    if (j0 >= 0) knn.emplace_back(i, j0, 0, d0);  // imgIdx 0 as BFMatcher
    if (j1 >= 0) knn.emplace_back(i, j1, 0, d1);
  }
}

}  // namespace

SiftOptions TestPhaseSift() {
  SiftOptions s;
  s.contrast_threshold = 0.02;
  s.max_features = 2000;
  return s;
}

cv::Mat DescriptorsAsFloat(const cv::Mat& descriptors) {
  if (descriptors.type() == CV_32F) return descriptors;
  cv::Mat f;
  descriptors.convertTo(f, CV_32F);
  return f;
}

Status SiftOptions::Check() const {
  if (max_features < 0) {
    return Violated("SiftOptions", "max_features", max_features,
                    "max_features >= 0");
  }
  if (num_octave_layers < 1) {
    return Violated("SiftOptions", "num_octave_layers", num_octave_layers,
                    "num_octave_layers >= 1");
  }
  if (!(contrast_threshold > 0)) {
    return Violated("SiftOptions", "contrast_threshold", contrast_threshold,
                    "contrast_threshold > 0");
  }
  if (!(edge_threshold > 0)) {
    return Violated("SiftOptions", "edge_threshold", edge_threshold,
                    "edge_threshold > 0");
  }
  if (!(sigma_px > 0)) {
    return Violated("SiftOptions", "sigma_px", sigma_px, "sigma_px > 0");
  }
  if (!(max_relative_depth_spread > 0)) {
    return Violated("SiftOptions", "max_relative_depth_spread",
                    max_relative_depth_spread, "max_relative_depth_spread > 0");
  }
  if (descriptor_type != CV_8U && descriptor_type != CV_32F) {
    return Violated("SiftOptions", "descriptor_type", descriptor_type,
                    "descriptor_type is CV_8U (0) or CV_32F (5)");
  }
  return Status::Ok();
}

StatusOr<LiftedFeatures> ExtractLiftedSift(const Camera& camera,
                                           const cv::Mat& color,
                                           const cv::Mat& depth_m,
                                           const SiftOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  RIR_RETURN_IF_ERROR(CheckDepthImage(camera, depth_m));
  if (color.empty() || (color.type() != CV_8UC3 && color.type() != CV_8UC1) ||
      color.size() != depth_m.size()) {
    std::ostringstream m;
    m << "colour image for camera '" << camera.name << "' is " << color.cols
      << "x" << color.rows << " of OpenCV type " << color.type()
      << ", expected " << depth_m.cols << "x" << depth_m.rows
      << " CV_8UC3 (BGR) or CV_8UC1";
    return InvalidArgumentError(m.str());
  }
  cv::Mat gray;
  if (color.channels() == 3) {
    cv::cvtColor(color, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = color;
  }
  cv::Mat mask;
  if (options.detect_on_valid_depth_only) mask = depth_m > 0.0f;

  cv::Ptr<cv::SIFT> sift =
      cv::SIFT::create(options.max_features, options.num_octave_layers,
                       options.contrast_threshold, options.edge_threshold,
                       options.sigma_px, options.descriptor_type);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(gray, mask, keypoints, descriptors);

  LiftedFeatures out;
  out.num_detected = static_cast<int>(keypoints.size());
  const float spread = static_cast<float>(options.max_relative_depth_spread);
  std::vector<int> kept;
  std::vector<float> kept_depth;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const float d =
        ReliableDepth(depth_m, keypoints[i].pt, spread, options.bilinear_depth);
    if (d <= 0.0f) continue;
    kept.push_back(static_cast<int>(i));
    kept_depth.push_back(d);
  }
  // Exact capacities: SfM holds these for every image of a sequence, and
  // push_back's doubling would leave up to half of them unused.
  out.keypoints.reserve(kept.size());
  out.points_camera.reserve(kept.size());
  for (size_t k = 0; k < kept.size(); ++k) {
    const cv::KeyPoint& kp = keypoints[kept[k]];
    out.keypoints.push_back(kp);
    out.points_camera.push_back(
        BackProject(camera, kp.pt.x, kp.pt.y, kept_depth[k]));
  }
  out.descriptors.create(static_cast<int>(kept.size()), descriptors.cols,
                         descriptors.type());
  for (size_t i = 0; i < kept.size(); ++i) {
    descriptors.row(kept[i]).copyTo(out.descriptors.row(static_cast<int>(i)));
  }
  return out;
}

void KeepImageBuffersInHeap() {
#ifdef __GLIBC__
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 64 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
  });
#endif
}

Status MatchOptions::Check() const {
  if (!(max_ratio > 0 && max_ratio <= 1)) {
    return Violated("MatchOptions", "max_ratio", max_ratio,
                    "0 < max_ratio <= 1");
  }
  if (!(max_distance > 0)) {
    return Violated("MatchOptions", "max_distance", max_distance,
                    "max_distance > 0");
  }
  return Status::Ok();
}

StatusOr<std::vector<cv::DMatch>> MatchDescriptors(
    const cv::Mat& query, const cv::Mat& train, const MatchOptions& options) {
  RIR_RETURN_IF_ERROR(options.Check());
  std::vector<cv::DMatch> result;
  if (query.empty() || train.empty()) return result;
  if ((query.type() != CV_32F && query.type() != CV_8U) ||
      train.type() != query.type() || query.cols != train.cols) {
    std::ostringstream m;
    m << "descriptors must be both CV_8U or both CV_32F, with equal columns;"
      << " query is " << query.rows << "x" << query.cols << " type "
      << query.type() << ", train is " << train.rows << "x" << train.cols
      << " type " << train.type();
    return InvalidArgumentError(m.str());
  }
  std::vector<std::vector<cv::DMatch>> forward;
  std::vector<int> reverse_best;
  if (options.method == MatchOptions::Method::kFlann) {
    FlannKnnMatch(query, train, 2, &forward);
    if (options.cross_check) {
      std::vector<std::vector<cv::DMatch>> reverse;
      FlannKnnMatch(train, query, 1, &reverse);
      reverse_best.assign(train.rows, -1);
      for (const auto& m : reverse) {
        if (!m.empty()) reverse_best[m[0].queryIdx] = m[0].trainIdx;
      }
    }
  } else {
    BruteForceKnn(query, train, &forward, &reverse_best);
  }
  for (const auto& knn : forward) {
    if (knn.empty()) continue;
    const cv::DMatch& best = knn[0];
    if (best.distance > options.max_distance) continue;
    // With a single train row there is no second neighbour to compare.
    if (options.max_ratio < 1 && knn.size() > 1 &&
        best.distance >= options.max_ratio * knn[1].distance)
      continue;
    if (options.cross_check && reverse_best[best.trainIdx] != best.queryIdx)
      continue;
    result.push_back(best);
  }
  std::sort(result.begin(), result.end(),
            [](const cv::DMatch& a, const cv::DMatch& b) {
              return a.queryIdx < b.queryIdx;
            });
  return result;
}

}  // namespace rir
