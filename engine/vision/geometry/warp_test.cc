#include "engine/vision/geometry/warp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "engine/vision/camera_model.h"

namespace rir {
namespace {

// An analytic scene in the world frame (z up): a wall at x = 3 m facing the
// cameras, and a box in front of it. Label 1 = wall, 2 = box.
struct Scene {
  Eigen::Vector3d box_min{1.6, -0.35, 0.5}, box_max{2.0, 0.25, 1.1};
  double wall_x_m = 3.0;

  // Nearest hit along the ray o + s * d (s > 0): distance and label, or
  // label 0 when nothing is hit.
  std::pair<double, int> Hit(const Eigen::Vector3d& o,
                             const Eigen::Vector3d& d) const {
    double best = std::numeric_limits<double>::infinity();
    int label = 0;
    if (d.x() > 1e-12) {
      best = (wall_x_m - o.x()) / d.x();
      label = 1;
    }
    double s_near = 0, s_far = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        if (o[i] < box_min[i] || o[i] > box_max[i]) s_far = -1;
        continue;
      }
      double a = (box_min[i] - o[i]) / d[i], b = (box_max[i] - o[i]) / d[i];
      if (a > b) std::swap(a, b);
      s_near = std::max(s_near, a);
      s_far = std::min(s_far, b);
    }
    if (s_near <= s_far && s_near > 0 && s_near < best) {
      best = s_near;
      label = 2;
    }
    return {best, label};
  }
};

// A camera looking along world +x from (0, y, 0.8), yawed by yaw_deg.
Rigid3d LookingAtWall(double y_m, double yaw_deg, double z_m = 0.8) {
  Eigen::Matrix3d optical_to_world;
  optical_to_world << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  return Rigid3d(Eigen::Quaterniond(yaw * optical_to_world),
                 Eigen::Vector3d(0.0, y_m, z_m));
}

struct Rendered {
  cv::Mat depth, color, labels;
};

Rendered Render(const Scene& scene, const Camera& camera,
                const Rigid3d& world_from_camera) {
  Rendered out;
  out.depth.create(camera.height, camera.width, CV_32FC1);
  out.color.create(camera.height, camera.width, CV_8UC3);
  out.labels.create(camera.height, camera.width, CV_32SC1);
  const Eigen::Matrix3d r = world_from_camera.rotation.toRotationMatrix();
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const Eigen::Vector3d ray_c = BackProject(camera, u, v, 1.0);
      const auto [s, label] =
          scene.Hit(world_from_camera.translation, r * ray_c);
      // s is along a ray with unit z in the camera, so s is the depth.
      out.depth.at<float>(v, u) = label ? static_cast<float>(s) : 0.0f;
      out.labels.at<int32_t>(v, u) = label;
      out.color.at<cv::Vec3b>(v, u) =
          label == 2 ? cv::Vec3b(30, 30, 220) : cv::Vec3b(200, 200, 200);
    }
  }
  return out;
}

Camera Kinect() {
  Camera camera;
  camera.fx = camera.fy = 585.0;
  camera.cx = 320.0;
  camera.cy = 240.0;
  return camera;
}

TEST(WarpTest, IdentityWarpReproducesTheSource) {
  const Camera camera = Kinect();
  const Scene scene;
  const Rigid3d pose = LookingAtWall(0.0, 0.0);
  const Rendered src = Render(scene, camera, pose);
  WarpResult r;
  ASSERT_TRUE(WarpView(camera, pose, src.depth, src.color, src.labels, camera,
                       pose, WarpOptions(), &r)
                  .ok());
  EXPECT_EQ(r.num_valid, camera.width * camera.height);
  EXPECT_LT(cv::norm(r.depth_m, src.depth, cv::NORM_INF), 1e-5);
  EXPECT_EQ(cv::norm(r.labels, src.labels, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(r.color, src.color, cv::NORM_INF), 0);
  EXPECT_EQ(r.source_index.at<int32_t>(100, 200), 100 * 640 + 200);
}

TEST(WarpTest, MovingForwardReducesDepthByTheMotion) {
  const Camera camera = Kinect();
  const Rigid3d source_pose = LookingAtWall(0.0, 0.0);
  // 0.5 m closer along the optical axis: a flat wall at 3 m becomes 2.5 m.
  const Rigid3d target_pose(
      source_pose.rotation,
      source_pose.translation + Eigen::Vector3d(0.5, 0, 0));
  cv::Mat depth(camera.height, camera.width, CV_32FC1, cv::Scalar(3.0f));
  WarpResult r;
  ASSERT_TRUE(WarpView(camera, source_pose, depth, cv::Mat(), cv::Mat(), camera,
                       target_pose, WarpOptions(), &r)
                  .ok());
  EXPECT_TRUE(r.color.empty());
  EXPECT_TRUE(r.labels.empty());
  // Zooming in by 3 / 2.5 covers the whole target without holes.
  EXPECT_EQ(r.num_valid, camera.width * camera.height);
  for (int v = 0; v < camera.height; v += 37) {
    for (int u = 0; u < camera.width; u += 41) {
      ASSERT_NEAR(r.depth_m.at<float>(v, u), 2.5f, 1e-5) << u << "," << v;
    }
  }
}

TEST(WarpTest, AgreesWithDirectRenderingAndHandlesOcclusion) {
  const Camera camera = Kinect();
  const Scene scene;
  const Rigid3d source_pose = LookingAtWall(0.0, 0.0);
  // Sideways and yawed: the box now hides wall the source saw, and some
  // wall the source could not see comes into view.
  const Rigid3d target_pose = LookingAtWall(0.35, -6.0, 0.9);
  const Rendered src = Render(scene, camera, source_pose);
  const Rendered truth = Render(scene, camera, target_pose);
  WarpResult r;
  ASSERT_TRUE(WarpView(camera, source_pose, src.depth, src.color, src.labels,
                       camera, target_pose, WarpOptions(), &r)
                  .ok());
  int overlap = 0, depth_ok = 0, label_ok = 0, color_ok = 0;
  int box_pixels = 0, box_hidden_by_wall = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const int truth_label = truth.labels.at<int32_t>(v, u);
      const bool valid = r.valid.at<uint8_t>(v, u) == 255;
      ASSERT_EQ(valid, r.depth_m.at<float>(v, u) > 0);
      if (truth_label == 2) {
        ++box_pixels;
        box_hidden_by_wall += valid && r.labels.at<int32_t>(v, u) == 1;
      }
      if (!valid || truth_label == 0) continue;
      ++overlap;
      const float d = truth.depth.at<float>(v, u);
      depth_ok += std::abs(r.depth_m.at<float>(v, u) - d) < 0.01f * d;
      label_ok += r.labels.at<int32_t>(v, u) == truth_label;
      color_ok +=
          r.color.at<cv::Vec3b>(v, u) == truth.color.at<cv::Vec3b>(v, u);
    }
  }
  ASSERT_GT(overlap, camera.width * camera.height / 2);
  EXPECT_GE(depth_ok, 0.99 * overlap) << depth_ok << " / " << overlap;
  EXPECT_GE(label_ok, 0.99 * overlap) << label_ok << " / " << overlap;
  EXPECT_GE(color_ok, 0.99 * overlap) << color_ok << " / " << overlap;
  // Occlusion: wall points behind the box project onto it, and lose.
  ASSERT_GT(box_pixels, 10000);
  EXPECT_LT(box_hidden_by_wall, 0.005 * box_pixels)
      << box_hidden_by_wall << " / " << box_pixels;
  // Wall the source never saw (disoccluded beside the box) stays invalid
  // rather than being filled across the box edge.
  int disoccluded = 0, disoccluded_filled = 0;
  const Rigid3d source_from_target = source_pose.Inverse() * target_pose;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      if (truth.labels.at<int32_t>(v, u) != 1) continue;
      const Eigen::Vector3d p_s =
          source_from_target *
          BackProject(camera, u, v, truth.depth.at<float>(v, u));
      Eigen::Vector2d uv;
      if (!Project(camera, p_s, &uv) || !IsInImage(camera, uv)) continue;
      const int su = static_cast<int>(std::lround(uv.x()));
      const int sv = static_cast<int>(std::lround(uv.y()));
      // Hidden in the source by a clear margin (not a boundary pixel).
      if (src.depth.at<float>(sv, su) < p_s.z() - 0.3) {
        ++disoccluded;
        disoccluded_filled += r.valid.at<uint8_t>(v, u) == 255;
      }
    }
  }
  ASSERT_GT(disoccluded, 1000);
  EXPECT_LT(disoccluded_filled, 0.02 * disoccluded)
      << disoccluded_filled << " / " << disoccluded;
}

TEST(WarpTest, HoleFillingClosesSamplingGaps) {
  // Without hole filling, a strongly slanted view leaves gaps between
  // splats; with it, nearly the whole overlap is covered.
  const Camera camera = Kinect();
  const Scene scene;
  const Rigid3d source_pose = LookingAtWall(0.0, 0.0);
  const Rigid3d target_pose = LookingAtWall(-0.6, 25.0, 0.8);
  const Rendered src = Render(scene, camera, source_pose);
  const Rendered truth = Render(scene, camera, target_pose);
  WarpOptions no_fill;
  no_fill.fill_holes = false;
  WarpResult filled, raw;
  ASSERT_TRUE(WarpView(camera, source_pose, src.depth, cv::Mat(), src.labels,
                       camera, target_pose, WarpOptions(), &filled)
                  .ok());
  ASSERT_TRUE(WarpView(camera, source_pose, src.depth, cv::Mat(), src.labels,
                       camera, target_pose, no_fill, &raw)
                  .ok());
  EXPECT_GT(filled.num_valid, raw.num_valid + 200);
  int filled_ok = 0, filled_total = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      if (filled.valid.at<uint8_t>(v, u) == 0 ||
          truth.labels.at<int32_t>(v, u) == 0)
        continue;
      ++filled_total;
      const float d = truth.depth.at<float>(v, u);
      filled_ok += std::abs(filled.depth_m.at<float>(v, u) - d) < 0.01f * d;
    }
  }
  EXPECT_GE(filled_ok, 0.99 * filled_total)
      << filled_ok << " / " << filled_total;
}

TEST(WarpTest, RejectsBadInputWithClearErrors) {
  const Camera camera = Kinect();
  const Rigid3d pose;
  WarpResult r;
  cv::Mat small(240, 320, CV_32FC1, cv::Scalar(1.0f));
  Status s = WarpView(camera, pose, small, cv::Mat(), cv::Mat(), camera, pose,
                      WarpOptions(), &r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("source depth"), std::string::npos) << s;
  cv::Mat depth(480, 640, CV_32FC1, cv::Scalar(1.0f));
  cv::Mat gray(480, 640, CV_8UC1);
  s = WarpView(camera, pose, depth, gray, cv::Mat(), camera, pose,
               WarpOptions(), &r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("source colour"), std::string::npos) << s;
  cv::Mat labels16(480, 640, CV_16UC1);
  EXPECT_FALSE(WarpView(camera, pose, depth, cv::Mat(), labels16, camera, pose,
                        WarpOptions(), &r)
                   .ok());
  Camera broken = camera;
  broken.fx = 0;
  s = WarpView(camera, pose, depth, cv::Mat(), cv::Mat(), broken, pose,
               WarpOptions(), &r);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("target camera"), std::string::npos) << s;
  WarpOptions bad;
  bad.max_splat_px = 0;
  EXPECT_FALSE(bad.Check().ok());
}

// Real Kinect data: 7-Scenes frame 8 warped into frame 20 with the
// ground-truth poses must agree with frame 20's own depth on most pixels
// seen by both (wrong units or a pose used backwards fail this badly).
TEST(WarpTest, SevenScenesFrame8Into20AgreesWithMeasuredDepth) {
  const char* root = std::getenv("RIR_DATA_DIR");
  const std::string dir =
      root ? std::string(root) + "/7scenes-redkitchen-a/" : std::string();
  auto read = [&](const char* stem, cv::Mat* depth_m, Rigid3d* pose) {
    const cv::Mat mm =
        cv::imread(dir + stem + ".depth.png", cv::IMREAD_UNCHANGED);
    std::ifstream in(dir + stem + ".pose.txt");
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) {
      if (!(in >> m(i / 4, i % 4))) return false;
    }
    if (mm.type() != CV_16UC1) return false;
    mm.convertTo(*depth_m, CV_32F, 1e-3);
    *pose = Rigid3d::FromMatrix(m);
    return true;
  };
  cv::Mat depth8, depth20;
  Rigid3d world_from_8, world_from_20;
  if (dir.empty() || !read("frame-000008", &depth8, &world_from_8) ||
      !read("frame-000020", &depth20, &world_from_20)) {
    GTEST_SKIP() << "7-Scenes frames 8 and 20 not found under RIR_DATA_DIR ("
                 << (dir.empty() ? "unset" : dir) << ")";
  }
  const Camera camera = Kinect();
  WarpResult r;
  ASSERT_TRUE(WarpView(camera, world_from_8, depth8, cv::Mat(), cv::Mat(),
                       camera, world_from_20, WarpOptions(), &r)
                  .ok());
  int both = 0, agree = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const float measured = depth20.at<float>(v, u);
      if (!r.valid.at<uint8_t>(v, u) || !(measured > 0)) continue;
      ++both;
      agree +=
          std::abs(r.depth_m.at<float>(v, u) - measured) < 0.05f * measured;
    }
  }
  ASSERT_GT(both, camera.width * camera.height / 3);
  EXPECT_GE(agree, 0.9 * both) << agree << " / " << both;
  // The same warp with the pose direction confused must disagree.
  ASSERT_TRUE(WarpView(camera, world_from_8.Inverse(), depth8, cv::Mat(),
                       cv::Mat(), camera, world_from_20.Inverse(),
                       WarpOptions(), &r)
                  .ok());
  int wrong_both = 0, wrong_agree = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const float measured = depth20.at<float>(v, u);
      if (!r.valid.at<uint8_t>(v, u) || !(measured > 0)) continue;
      ++wrong_both;
      wrong_agree +=
          std::abs(r.depth_m.at<float>(v, u) - measured) < 0.05f * measured;
    }
  }
  EXPECT_LT(wrong_agree, 0.9 * wrong_both)
      << wrong_agree << " / " << wrong_both;
}

}  // namespace
}  // namespace rir
