// The dense depth check of pairwise alignments (depth_check.h), on depth
// maps rendered by ray casting a small synthetic room with known poses.
#include "engine/vision/geometry/depth_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rir {
namespace {

// A room: floor z = 0, walls x = +-2, y = +-2, ceiling z = 2.5, and a box
// [0.5, 1.0] x [-0.3, 0.3] x [0, 0.8]. Returns the depth along the camera's
// optical axis of the first hit, or 0.
double CastDepth(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                 const Eigen::Vector3d& optical_axis) {
  double best = std::numeric_limits<double>::infinity();
  auto plane = [&](int axis, double value) {
    if (std::abs(dir[axis]) < 1e-12) return;
    const double s = (value - origin[axis]) / dir[axis];
    if (s > 1e-6 && s < best) best = s;
  };
  plane(0, 2.0), plane(0, -2.0), plane(1, 2.0), plane(1, -2.0);
  plane(2, 0.0), plane(2, 2.5);
  // Slab test for the box.
  const Eigen::Vector3d lo(0.5, -0.3, 0.0), hi(1.0, 0.3, 0.8);
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  bool hit = true;
  for (int k = 0; k < 3 && hit; ++k) {
    if (std::abs(dir[k]) < 1e-12) {
      hit = origin[k] >= lo[k] && origin[k] <= hi[k];
      continue;
    }
    double a = (lo[k] - origin[k]) / dir[k], b = (hi[k] - origin[k]) / dir[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a), t1 = std::min(t1, b);
    hit = t0 <= t1;
  }
  if (hit && t0 > 1e-6 && t0 < best) best = t0;
  if (!std::isfinite(best)) return 0;
  return best * dir.dot(optical_axis);
}

Camera TestCamera() {
  Camera c;
  c.width = 320, c.height = 240;
  c.fx = c.fy = 285.0, c.cx = 159.5, c.cy = 119.5;
  return c;
}

// world_from_camera looking along +x from (x, y, 1.2 m) with a yaw and a
// downward tilt; optical axes: z forward, x right, y down.
Rigid3d CameraPose(double x, double y, double yaw_rad, double tilt_rad) {
  Eigen::Matrix3d base_from_optical;
  base_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      base_from_optical;
  return Rigid3d(Eigen::Quaterniond(r), Eigen::Vector3d(x, y, 1.2));
}

cv::Mat Render(const Camera& c, const Rigid3d& world_from_camera) {
  cv::Mat depth(c.height, c.width, CV_32FC1);
  const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d ray((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
      depth.at<float>(v, u) = static_cast<float>(CastDepth(
          world_from_camera.translation, (r * ray).normalized(), r.col(2)));
    }
  }
  return depth;
}

class DepthCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world_from_a_ = CameraPose(-1.0, 0.2, 0.0, 0.3);
    world_from_b_ = CameraPose(-0.7, -0.1, 0.35, 0.3);
    a_ = MakeCoarseDepth(Render(camera_, world_from_a_));
    b_ = MakeCoarseDepth(Render(camera_, world_from_b_));
  }
  DepthCheckResult Check(const Rigid3d& a_from_b) const {
    return CheckDepthConsistency(camera_, a_, camera_, b_, a_from_b, {});
  }
  Rigid3d TrueAFromB() const { return world_from_a_.Inverse() * world_from_b_; }

  Camera camera_ = TestCamera();
  Rigid3d world_from_a_, world_from_b_;
  CoarseDepth a_, b_;
};

TEST_F(DepthCheckTest, CoarseMapHasCellsOfAFortiethOfTheWidth) {
  EXPECT_EQ(a_.cell_px, 8);
  EXPECT_EQ(a_.min_med_max.cols, 40);
  EXPECT_EQ(a_.min_med_max.rows, 30);
  const cv::Vec3f cell = a_.min_med_max.at<cv::Vec3f>(15, 20);
  EXPECT_GT(cell[1], 0.5f);
  EXPECT_LE(cell[0], cell[1]);
  EXPECT_LE(cell[1], cell[2]);
}

TEST_F(DepthCheckTest, TrueTransformPasses) {
  const DepthCheckResult r = Check(TrueAFromB());
  EXPECT_TRUE(r.passed) << r.failure;
  EXPECT_GT(r.b_in_a.overlap, 300);
  // Not all agree: cells one image sees behind the box's silhouette are
  // occluded in the other (neither agreement nor violation).
  EXPECT_GT(r.b_in_a.agree_fraction(), 0.9);
  EXPECT_LT(r.b_in_a.violation_fraction(), 0.02);
  EXPECT_GT(r.a_in_b.agree_fraction(), 0.9);
  EXPECT_LT(r.a_in_b.violation_fraction(), 0.02);
}

TEST_F(DepthCheckTest, WrongTransformsFail) {
  // 30 cm towards the scene: b's surfaces land in front of a's.
  Rigid3d closer = TrueAFromB();
  closer.translation.z() -= 0.3;
  DepthCheckResult r = Check(closer);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.failure.find("depth check"), std::string::npos) << r.failure;
  // 20 degrees of yaw: the walls and the box no longer line up.
  Rigid3d turned = TrueAFromB();
  turned.rotation =
      Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()) * turned.rotation;
  r = Check(turned);
  EXPECT_FALSE(r.passed) << r.b_in_a.agree << "/" << r.b_in_a.overlap;
}

TEST_F(DepthCheckTest, EmptyDepthOrTinyOverlapIsNotJudged) {
  EXPECT_TRUE(CheckDepthConsistency(camera_, a_, camera_, CoarseDepth{},
                                    TrueAFromB(), {})
                  .passed);
  // Facing away from each other: nothing lands in the other's view.
  Rigid3d away = TrueAFromB();
  away.rotation =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()) * away.rotation;
  const DepthCheckResult r = Check(away);
  EXPECT_LT(r.b_in_a.overlap, DepthCheckOptions{}.min_overlap_cells);
  EXPECT_TRUE(r.passed);
}

TEST(DepthCheckOptionsTest, BadOptionsAreNamed) {
  DepthCheckOptions o;
  o.min_agree_fraction = 1.5;
  EXPECT_NE(o.Check().message().find("min_agree_fraction = 1.5"),
            std::string::npos);
  o = {};
  o.min_overlap_cells = 0;
  EXPECT_NE(o.Check().message().find("min_overlap_cells = 0"),
            std::string::npos);
  EXPECT_TRUE(DepthCheckOptions{}.Check().ok());
}

}  // namespace
}  // namespace rir
