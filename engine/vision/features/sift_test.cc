#include "engine/vision/features/sift.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "engine/vision/geometry/rigid3_estimator.h"

namespace rir {
namespace {

// The 7-Scenes sample: Kinect v1, fx = fy = 585, cx = 320, cy = 240.
Camera SevenScenesCamera() {
  Camera camera;
  camera.name = "kinect";
  camera.fx = camera.fy = 585.0;
  camera.cx = 320.0;
  camera.cy = 240.0;
  return camera;
}

std::string SevenScenesDir() {
  const char* root = std::getenv("RIR_DATA_DIR");
  return root ? std::string(root) + "/7scenes-redkitchen-a/" : std::string();
}

struct Frame {
  cv::Mat color, depth_m;
  Rigid3d world_from_camera;
};

// Reads frame-NNNNNN.{color,depth}.png and .pose.txt with OpenCV directly.
bool ReadFrame(const std::string& dir, int index, Frame* frame) {
  char stem[64];
  std::snprintf(stem, sizeof(stem), "frame-%06d", index);
  const std::string base = dir + stem;
  frame->color = cv::imread(base + ".color.png", cv::IMREAD_COLOR);
  const cv::Mat depth_mm =
      cv::imread(base + ".depth.png", cv::IMREAD_UNCHANGED);
  if (frame->color.empty() || depth_mm.type() != CV_16UC1) return false;
  depth_mm.convertTo(frame->depth_m, CV_32F, 1e-3);
  std::ifstream pose(base + ".pose.txt");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    if (!(pose >> m(i / 4, i % 4))) return false;
  }
  frame->world_from_camera = Rigid3d::FromMatrix(m);
  return true;
}

TEST(SiftTest, LiftsHundredsOfKeypointsOnARealImage) {
  const std::string dir = SevenScenesDir();
  Frame frame;
  if (dir.empty() || !ReadFrame(dir, 8, &frame)) {
    GTEST_SKIP() << "7-Scenes sample not found under RIR_DATA_DIR ("
                 << (dir.empty() ? "unset" : dir) << ")";
  }
  const Camera camera = SevenScenesCamera();
  StatusOr<LiftedFeatures> f =
      ExtractLiftedSift(camera, frame.color, frame.depth_m);
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_GE(f->keypoints.size(), 300u);
  EXPECT_LE(f->keypoints.size(), 1000u);
  EXPECT_LE(f->keypoints.size(), static_cast<size_t>(f->num_detected));
  ASSERT_EQ(f->descriptors.rows, static_cast<int>(f->keypoints.size()));
  ASSERT_EQ(f->points_camera.size(), f->keypoints.size());
  EXPECT_EQ(f->descriptors.cols, 128);
  for (size_t i = 0; i < f->keypoints.size(); ++i) {
    const Eigen::Vector3d& p = f->points_camera[i];
    // Kinect v1 range, and the point projects back onto its keypoint.
    ASSERT_GT(p.z(), 0.3);
    ASSERT_LT(p.z(), 8.0);
    EXPECT_NEAR(camera.fx * p.x() / p.z() + camera.cx, f->keypoints[i].pt.x,
                1e-6);
  }
}

TEST(SiftTest, MatchingAndRansacGiveTheGroundTruthRelativePose) {
  const std::string dir = SevenScenesDir();
  Frame a, b;
  if (dir.empty() || !ReadFrame(dir, 8, &a) || !ReadFrame(dir, 9, &b)) {
    GTEST_SKIP() << "7-Scenes frames 8 and 9 not found under RIR_DATA_DIR ("
                 << (dir.empty() ? "unset" : dir) << ")";
  }
  const Camera camera = SevenScenesCamera();
  StatusOr<LiftedFeatures> fa = ExtractLiftedSift(camera, a.color, a.depth_m);
  StatusOr<LiftedFeatures> fb = ExtractLiftedSift(camera, b.color, b.depth_m);
  ASSERT_TRUE(fa.ok() && fb.ok());
  StatusOr<std::vector<cv::DMatch>> matches =
      MatchDescriptors(fa->descriptors, fb->descriptors);
  ASSERT_TRUE(matches.ok()) << matches.status();
  ASSERT_GE(matches->size(), 100u);
  std::vector<Eigen::Vector3d> src, dst;
  for (const cv::DMatch& m : *matches) {
    src.push_back(fa->points_camera[m.queryIdx]);
    dst.push_back(fb->points_camera[m.trainIdx]);
  }
  RansacOptions options;
  // Kinect v1 depth noise is ~1 cm at 2-3 m; a looser threshold admits
  // far points whose noise biases the least-squares refinement.
  options.max_error = 0.01;
  const Rigid3dRansacResult result = EstimateRigid3dRansac(src, dst, options);
  ASSERT_TRUE(result.report.success);
  EXPECT_GE(result.report.support.num_inliers, 50u);
  const Rigid3d truth_b_from_a =
      b.world_from_camera.Inverse() * a.world_from_camera;
  const double rotation_error_deg =
      RotationDistanceDeg(result.dst_from_src, truth_b_from_a);
  const double translation_error_m =
      (result.dst_from_src.translation - truth_b_from_a.translation).norm();
  EXPECT_LT(rotation_error_deg, 0.5);
  EXPECT_LT(translation_error_m, 0.01);
  RecordProperty("rotation_error_deg", std::to_string(rotation_error_deg));
  RecordProperty("translation_error_m", std::to_string(translation_error_m));
}

TEST(SiftTest, ByteDescriptorsAreLosslessAndMatchLikeTheFloatOnes) {
  const std::string dir = SevenScenesDir();
  Frame a, b;
  if (dir.empty() || !ReadFrame(dir, 8, &a) || !ReadFrame(dir, 9, &b)) {
    GTEST_SKIP() << "7-Scenes frames 8 and 9 not found under RIR_DATA_DIR ("
                 << (dir.empty() ? "unset" : dir) << ")";
  }
  const Camera camera = SevenScenesCamera();
  SiftOptions as_float, as_byte;
  as_float.descriptor_type = CV_32F;
  as_byte.descriptor_type = CV_8U;
  StatusOr<LiftedFeatures> fa =
      ExtractLiftedSift(camera, a.color, a.depth_m, as_float);
  StatusOr<LiftedFeatures> fb =
      ExtractLiftedSift(camera, b.color, b.depth_m, as_float);
  StatusOr<LiftedFeatures> ba =
      ExtractLiftedSift(camera, a.color, a.depth_m, as_byte);
  StatusOr<LiftedFeatures> bb =
      ExtractLiftedSift(camera, b.color, b.depth_m, as_byte);
  ASSERT_TRUE(fa.ok() && fb.ok() && ba.ok() && bb.ok());
  ASSERT_EQ(fa->descriptors.type(), CV_32F);
  ASSERT_EQ(ba->descriptors.type(), CV_8U);
  ASSERT_EQ(ba->keypoints.size(), fa->keypoints.size());
  ASSERT_GE(ba->keypoints.size(), 300u);
  // Same keypoints, and every float element is the byte's integer value.
  cv::Mat widened;
  ba->descriptors.convertTo(widened, CV_32F);
  EXPECT_EQ(cv::norm(widened, fa->descriptors, cv::NORM_INF), 0.0);
  for (size_t i = 0; i < ba->keypoints.size(); ++i) {
    ASSERT_EQ(ba->keypoints[i].pt, fa->keypoints[i].pt);
    ASSERT_EQ(ba->points_camera[i], fa->points_camera[i]);
  }
  // Matching gives identical matches and distances on both types, and the
  // same as two cv::BFMatcher passes (the definition of the brute force).
  StatusOr<std::vector<cv::DMatch>> mf =
      MatchDescriptors(fa->descriptors, fb->descriptors);
  StatusOr<std::vector<cv::DMatch>> mb =
      MatchDescriptors(ba->descriptors, bb->descriptors);
  ASSERT_TRUE(mf.ok() && mb.ok());
  ASSERT_GE(mf->size(), 100u);
  cv::BFMatcher bf(cv::NORM_L2);
  std::vector<std::vector<cv::DMatch>> forward, reverse;
  bf.knnMatch(fa->descriptors, fb->descriptors, forward, 2);
  bf.knnMatch(fb->descriptors, fa->descriptors, reverse, 1);
  std::vector<cv::DMatch> expected;
  for (const auto& knn : forward) {
    if (knn.size() == 2 && knn[0].distance < 0.8 * knn[1].distance &&
        reverse[knn[0].trainIdx][0].trainIdx == knn[0].queryIdx) {
      expected.push_back(knn[0]);
    }
  }
  for (const std::vector<cv::DMatch>* m : {&*mf, &*mb}) {
    ASSERT_EQ(m->size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_EQ((*m)[i].queryIdx, expected[i].queryIdx);
      EXPECT_EQ((*m)[i].trainIdx, expected[i].trainIdx);
      EXPECT_EQ((*m)[i].distance, expected[i].distance);
    }
  }
}

TEST(SiftTest, MutualRatioMatchingOnSyntheticDescriptors) {
  // Train = query rows permuted plus small noise, plus distractors far away:
  // every query row must find exactly its permuted partner.
  std::mt19937 rng(3);
  std::normal_distribution<float> value(0.0f, 1.0f), noise(0.0f, 0.01f);
  const int n = 200;
  cv::Mat query(n, 128, CV_32F), train(n + 50, 128, CV_32F);
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[i] = (i * 37 + 11) % n;
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 128; ++c) {
      const float x = value(rng);
      query.at<float>(i, c) = x;
      train.at<float>(perm[i], c) = x + noise(rng);
    }
  }
  for (int i = n; i < n + 50; ++i) {
    for (int c = 0; c < 128; ++c) train.at<float>(i, c) = 10 + value(rng);
  }
  for (auto method :
       {MatchOptions::Method::kBruteForce, MatchOptions::Method::kFlann}) {
    MatchOptions options;
    options.method = method;
    StatusOr<std::vector<cv::DMatch>> m =
        MatchDescriptors(query, train, options);
    ASSERT_TRUE(m.ok());
    ASSERT_EQ(m->size(), static_cast<size_t>(n));
    for (const cv::DMatch& d : *m) EXPECT_EQ(d.trainIdx, perm[d.queryIdx]);
  }
  // A duplicate of query 0's partner makes it ambiguous: the ratio test
  // drops it.
  train.row(perm[0]).copyTo(train.row(n));
  StatusOr<std::vector<cv::DMatch>> m = MatchDescriptors(query, train);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->size(), static_cast<size_t>(n - 1));
  for (const cv::DMatch& d : *m) EXPECT_NE(d.queryIdx, 0);
}

// Distance of p from the plane n . x = d.
double PlaneDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                     double d) {
  return std::abs(n.dot(p) - d);
}

TEST(SiftTest, SubPixelKeypointsAreLiftedOntoASlantedPlane) {
  // Random texture on a plane slanted 60 degrees about the y axis: the depth
  // changes by millimetres per pixel (more at the far side), so the nearest
  // pixel's depth is off at a sub-pixel keypoint; bilinear depth is not.
  const Camera camera = SevenScenesCamera();
  cv::RNG rng(5);
  cv::Mat noise(60, 80, CV_8UC1);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::Mat color;
  cv::resize(noise, color, cv::Size(640, 480), 0, 0, cv::INTER_CUBIC);
  const Eigen::Vector3d n =
      Eigen::Vector3d(std::sin(1.047), 0, -std::cos(1.047));
  const double d = -1.5 * std::cos(1.047);  // passes through (0, 0, 1.5)
  cv::Mat depth(480, 640, CV_32FC1);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray((u - camera.cx) / camera.fx,
                                (v - camera.cy) / camera.fy, 1.0);
      depth.at<float>(v, u) = static_cast<float>(d / n.dot(ray));
    }
  }
  SiftOptions options;
  double max_bilinear_m = 0, max_nearest_m = 0;
  size_t lifted = 0;
  for (bool bilinear : {true, false}) {
    options.bilinear_depth = bilinear;
    StatusOr<LiftedFeatures> f =
        ExtractLiftedSift(camera, color, depth, options);
    ASSERT_TRUE(f.ok()) << f.status();
    ASSERT_GE(f->points_camera.size(), 100u);
    if (bilinear) lifted = f->points_camera.size();
    for (const Eigen::Vector3d& p : f->points_camera) {
      double& worst = bilinear ? max_bilinear_m : max_nearest_m;
      worst = std::max(worst, PlaneDistance(p, n, d));
    }
  }
  RecordProperty("lifted", std::to_string(lifted));
  std::cout << "max distance from the plane: bilinear " << max_bilinear_m
            << " m, nearest " << max_nearest_m << " m\n";
  // 1/z is linear in the pixel on a plane, so bilinear z is off by a second-
  // order term only (measured 0.2 mm at the far, steep end; nearest: 10 mm).
  EXPECT_LT(max_bilinear_m, 5e-4);
  EXPECT_GT(max_nearest_m, 10 * max_bilinear_m);
}

TEST(SiftTest, BadInputIsReportedNotCrashed) {
  const Camera camera = SevenScenesCamera();
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.0f));
  cv::Mat small(100, 100, CV_8UC3);
  StatusOr<LiftedFeatures> f = ExtractLiftedSift(camera, small, depth);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("colour image"), std::string::npos);
  cv::Mat color(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat depth_mm(480, 640, CV_16UC1);
  EXPECT_FALSE(ExtractLiftedSift(camera, color, depth_mm).ok());
  // A blank image has no keypoints: an empty, consistent result.
  f = ExtractLiftedSift(camera, color, depth);
  ASSERT_TRUE(f.ok());
  EXPECT_TRUE(f->keypoints.empty());
  EXPECT_EQ(f->descriptors.rows, 0);
  EXPECT_FALSE(
      MatchDescriptors(cv::Mat(5, 128, CV_32F), cv::Mat(5, 64, CV_32F)).ok());
  EXPECT_TRUE(MatchDescriptors(cv::Mat(), cv::Mat(5, 128, CV_32F))->empty());
  // Mixed element types, and types SIFT never gives, are errors.
  StatusOr<std::vector<cv::DMatch>> mixed = MatchDescriptors(
      cv::Mat(5, 128, CV_8U, cv::Scalar(1)), cv::Mat(5, 128, CV_32F));
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.status().message().find("both CV_8U or both CV_32F"),
            std::string::npos);
  EXPECT_FALSE(MatchDescriptors(cv::Mat(5, 128, CV_64F, cv::Scalar(1)),
                                cv::Mat(5, 128, CV_64F, cv::Scalar(1)))
                   .ok());
  SiftOptions bad_type;
  bad_type.descriptor_type = CV_16U;
  ASSERT_FALSE(bad_type.Check().ok());
  EXPECT_NE(bad_type.Check().message().find("descriptor_type"),
            std::string::npos);
  MatchOptions bad;
  bad.max_ratio = 0;
  EXPECT_FALSE(bad.Check().ok());
}

}  // namespace
}  // namespace rir
