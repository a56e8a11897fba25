// The rig consistency check (depth_check.h) on coarse depth maps ray cast in
// a synthetic room seen by a four-camera rig at two known base poses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/vision/geometry/depth_check.h"

namespace rir::sfm {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Range along `dir` to the first surface of a furnished room, or inf: the
// room's walls x in [-2.5, 2.5], y in [-1.8, 1.8], floor z = 0 and ceiling
// z = 2.6, plus a counter along the x = 2.5 wall, a cupboard on the y = 1.8
// wall and a table in the middle (axis-aligned boxes).
double RoomRange(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) {
  double best = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d lo(-2.5, -1.8, 0.0), hi(2.5, 1.8, 2.6);
  for (int k = 0; k < 3; ++k) {
    if (std::abs(dir[k]) < 1e-12) continue;
    const double s = ((dir[k] > 0 ? hi[k] : lo[k]) - origin[k]) / dir[k];
    if (s > 1e-6) best = std::min(best, s);
  }
  const Eigen::Vector3d boxes[][2] = {
      {{1.9, -1.8, 0.0}, {2.5, 1.2, 0.9}},     // counter
      {{-1.2, 1.3, 0.0}, {0.4, 1.8, 1.9}},     // cupboard
      {{0.3, -1.1, 0.0}, {1.1, -0.3, 0.75}}};  // table
  for (const auto& box : boxes) {
    double t0 = 0, t1 = std::numeric_limits<double>::infinity();
    bool hit = true;
    for (int k = 0; k < 3 && hit; ++k) {
      if (std::abs(dir[k]) < 1e-12) {
        hit = origin[k] >= box[0][k] && origin[k] <= box[1][k];
        continue;
      }
      double a = (box[0][k] - origin[k]) / dir[k];
      double b = (box[1][k] - origin[k]) / dir[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a), t1 = std::min(t1, b);
      hit = t0 <= t1;
    }
    if (hit && t0 > 1e-6) best = std::min(best, t0);
  }
  return best;
}

// Four cameras 90 deg apart in yaw, 6 cm from the rig centre, 1.3 m up,
// tilted down by 0.25 rad; optical frame: z forward, x right, y down.
Rig FourCameraRig() {
  Rig rig;
  Eigen::Matrix3d base_from_optical;
  base_from_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  for (int c = 0; c < 4; ++c) {
    Camera cam;
    cam.name = "cam" + std::to_string(c);
    cam.width = 320, cam.height = 240;
    cam.fx = cam.fy = 285.0, cam.cx = 159.5, cam.cy = 119.5;
    const double yaw = c * kPi / 2;
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitY()).toRotationMatrix() *
        base_from_optical;
    cam.base_from_camera = Rigid3d(
        Eigen::Quaterniond(r),
        Eigen::Vector3d(0.06 * std::cos(yaw), 0.06 * std::sin(yaw), 1.3));
    rig.cameras.push_back(cam);
  }
  return rig;
}

// The coarse depth of every camera of the rig at world_from_base.
std::vector<CoarseDepth> RenderFrame(const Rig& rig,
                                     const Rigid3d& world_from_base) {
  std::vector<CoarseDepth> out;
  for (const Camera& c : rig.cameras) {
    const Rigid3d world_from_camera = world_from_base * c.base_from_camera;
    const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
    cv::Mat depth(c.height, c.width, CV_32FC1);
    for (int v = 0; v < c.height; ++v) {
      for (int u = 0; u < c.width; ++u) {
        const Eigen::Vector3d ray((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
        const double range =
            RoomRange(world_from_camera.translation, (r * ray).normalized());
        depth.at<float>(v, u) =
            std::isfinite(range) ? static_cast<float>(range / ray.norm()) : 0;
      }
    }
    out.push_back(MakeCoarseDepth(depth));
  }
  return out;
}

Rigid3d Base(double x, double y, double yaw_rad) {
  return Pose2d{x, y, yaw_rad}.ToRigid3d(0.0);
}

class RigCheckTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig_ = FourCameraRig();
    world_from_a_ = Base(-0.6, 0.1, 0.2);
    world_from_b_ = Base(-0.3, 0.1, 0.2);  // one 0.30 m step along x
    a_ = RenderFrame(rig_, world_from_a_);
    b_ = RenderFrame(rig_, world_from_b_);
  }
  // camera_a of frame a from camera_b of frame b when frame b's base is
  // believed to be at world_from_b.
  Rigid3d CameraAFromB(int camera_a, int camera_b,
                       const Rigid3d& world_from_b) const {
    return (world_from_a_ * rig_.cameras[camera_a].base_from_camera).Inverse() *
           world_from_b * rig_.cameras[camera_b].base_from_camera;
  }
  Rig rig_;
  Rigid3d world_from_a_, world_from_b_;
  std::vector<CoarseDepth> a_, b_;
};

TEST_F(RigCheckTest, TrueTransformAgreesInTheOtherCameras) {
  const RigCheckResult r = CheckRigConsistency(
      rig_, a_, b_, 1, 1, CameraAFromB(1, 1, world_from_b_), {});
  EXPECT_TRUE(r.passed) << r.failure;
  EXPECT_GE(r.camera_pairs, 3);
  EXPECT_GT(r.pooled.agree_fraction(), 0.95);
  EXPECT_LT(r.pooled.violation_fraction(), 0.02);
}

TEST_F(RigCheckTest, SlideOfOneStepIsContradictedByTheOtherCameras) {
  // The false alignment puts frame b where frame a is (the 0.30 m step
  // missing), as a texture with a 0.30 m period on the wall camera 1 sees
  // would. Cameras 0 and 2 look along the slide and see their surfaces
  // 0.3 m off; camera 3 looks across it and mostly agrees, as does the
  // floor, so in this sparse room the pooled figures are near the bounds
  // (agreement 0.47, free space 0.26; the demo's cluttered rooms give
  // 0.19-0.34 and 0.33-0.41).
  const RigCheckResult r = CheckRigConsistency(
      rig_, a_, b_, 1, 1, CameraAFromB(1, 1, world_from_a_), {});
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.failure.find("rig check"), std::string::npos) << r.failure;
  EXPECT_LT(r.pooled.agree_fraction(), 0.5);
  EXPECT_GT(r.pooled.violation_fraction(), 0.25);
  EXPECT_LT(r.worst_agree_fraction, 0.2);
  EXPECT_EQ(r.worst_camera_a % 2, 0);  // camera 0 or 2
}

TEST_F(RigCheckTest, CrossCameraPairImpliesTheSameRigMotion) {
  // Pair (frame a cam 0, frame b cam 1): the implied base motion is the
  // same, so the true transform passes and the slid one shows the same
  // contradicted camera pair. Known limit of pooling the counts: here the
  // slide's pooled agreement is 0.56 (four camera pairs judged, two of them
  // across the slide), so it is NOT rejected; only the worst camera pair
  // (0.09) shows it.
  const RigCheckResult t = CheckRigConsistency(
      rig_, a_, b_, 0, 1, CameraAFromB(0, 1, world_from_b_), {});
  EXPECT_TRUE(t.passed) << t.failure;
  EXPECT_GT(t.pooled.agree_fraction(), 0.95);
  const RigCheckResult s = CheckRigConsistency(
      rig_, a_, b_, 0, 1, CameraAFromB(0, 1, world_from_a_), {});
  EXPECT_LT(s.pooled.agree_fraction(), t.pooled.agree_fraction() - 0.3);
  EXPECT_LT(s.worst_agree_fraction, 0.2);
}

TEST_F(RigCheckTest, MissingDepthIsNotAContradiction) {
  const std::vector<CoarseDepth> empty(4);
  const RigCheckResult r = CheckRigConsistency(
      rig_, a_, empty, 1, 1, CameraAFromB(1, 1, world_from_a_), {});
  EXPECT_TRUE(r.passed);
  EXPECT_EQ(r.camera_pairs, 0);
  // Maps that do not match the rig (an older keypoint stage) are skipped.
  EXPECT_TRUE(CheckRigConsistency(rig_, {}, {}, 1, 1, Rigid3d(), {}).passed);
}

TEST(RigCheckOptionsTest, RejectsInvalidValues) {
  RigCheckOptions o;
  EXPECT_TRUE(o.Check().ok());
  o.max_violation_fraction = 1.5;
  const Status s = o.Check();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("max_violation_fraction"), std::string::npos);
  o = RigCheckOptions();
  o.min_pooled_cells = 0;
  EXPECT_FALSE(o.Check().ok());
}

}  // namespace
}  // namespace rir::sfm
