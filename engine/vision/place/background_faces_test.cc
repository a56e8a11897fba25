// The two faces of a surface thinner than a voxel: a wall between two rooms
// whose faces lie in one plane (the simulator's rooms share their walls'
// polygons). Each room's views label the wall with its own instance and
// colour; the model keeps both, and its render shows each room its own
// face, however many more views the other room had.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "engine/vision/place/background_model.h"
#include "engine/vision/place/background_render.h"
#include "engine/vision/place/background_test_scene.h"

namespace rir {
namespace {

using namespace background_test;

constexpr double kWallX = 2.0;  // the plane x = 2, y in [0, 3], z in [0, 2.5]
constexpr int32_t kWestId = 1, kEastId = 3;
const cv::Vec3b kWestBgr(40, 40, 220), kEastBgr(220, 80, 40);

InstanceTable TwoRooms() {
  InstanceTable t;
  t.instances[kWestId] = InstanceInfo{kWestId, "wall", false, kWestBgr, ""};
  t.instances[kEastId] =
      InstanceInfo{kEastId, "partition", false, kEastBgr, ""};
  return t;
}

// The wall seen from `eye`: depth where the ray meets the wall's rectangle,
// 0 elsewhere; the room's label and paint on the side the eye is on.
void ViewWall(const Camera& cam, const Rigid3d& world_from_camera,
              cv::Mat* depth, cv::Mat* labels, cv::Mat* color) {
  *depth = cv::Mat::zeros(cam.height, cam.width, CV_32FC1);
  *labels = cv::Mat::zeros(cam.height, cam.width, CV_32SC1);
  *color = cv::Mat::zeros(cam.height, cam.width, CV_8UC3);
  const Eigen::Matrix3d R = world_from_camera.rotation.toRotationMatrix();
  const Eigen::Vector3d o = world_from_camera.translation;
  const bool west = o.x() < kWallX;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d =
          R * Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1);
      if (std::abs(d.x()) < 1e-9) continue;
      const double t = (kWallX - o.x()) / d.x();
      const Eigen::Vector3d p = o + t * d;
      if (t <= 0 || p.y() < 0 || p.y() > 3 || p.z() < 0 || p.z() > 2.5) {
        continue;
      }
      depth->at<float>(v, u) = static_cast<float>(t);
      labels->at<int32_t>(v, u) = west ? kWestId : kEastId;
      color->at<cv::Vec3b>(v, u) = west ? kWestBgr : kEastBgr;
    }
  }
}

// Three views from the west room, one from the east: the west face has
// the majority of every leaf's pixels.
BackgroundModel BuildWall() {
  BackgroundOptions o;
  o.resolution_m = 0.02;
  o.pixel_stride = 2;
  o.max_range_m = 6;
  StatusOr<BackgroundBuilder> b = BackgroundBuilder::Create(o, TwoRooms());
  EXPECT_TRUE(b.ok()) << b.status();
  const Camera cam = TestCamera();
  for (const Rigid3d& pose :
       {LookPose(Eigen::Vector3d(0.6, 1.5, 1.2), 0.0, 0.0),
        LookPose(Eigen::Vector3d(0.5, 1.0, 1.4), 0.2, -0.1),
        LookPose(Eigen::Vector3d(0.7, 2.0, 1.0), -0.2, 0.1),
        LookPose(Eigen::Vector3d(3.9, 1.4, 1.25), M_PI, 0.0)}) {
    cv::Mat depth, labels, color;
    ViewWall(cam, pose, &depth, &labels, &color);
    EXPECT_TRUE(b->Insert(cam, pose, depth, color, labels).ok());
  }
  return b->Finish("background_faces_test");
}

// Shares of the wall pixels (rendered depth) that show `id` in a colour
// within 10 of `bgr`, and that show `other`.
void Shares(const BackgroundRender& r, int32_t id, const cv::Vec3b& bgr,
            int32_t other, double* own_share, double* other_share) {
  int64_t n = 0, own = 0, others = 0;
  for (int v = 0; v < r.depth.rows; ++v) {
    for (int u = 0; u < r.depth.cols; ++u) {
      if (!(r.depth.at<float>(v, u) > 0)) continue;
      ++n;
      const cv::Vec3b c = r.color.at<cv::Vec3b>(v, u);
      own += r.instance.at<int32_t>(v, u) == id &&
             std::abs(c[0] - bgr[0]) <= 10 && std::abs(c[1] - bgr[1]) <= 10 &&
             std::abs(c[2] - bgr[2]) <= 10;
      others += r.instance.at<int32_t>(v, u) == other;
    }
  }
  ASSERT_GT(n, 100000);
  *own_share = static_cast<double>(own) / n;
  *other_share = static_cast<double>(others) / n;
}

TEST(BackgroundFacesTest, EachRoomSeesItsOwnFaceOfASharedWall) {
  const BackgroundModel model = BuildWall();
  // The leaves seen from both rooms keep both faces, the majority in front;
  // a leaf seen from one room only shows nothing to the other.
  int64_t two_faced = 0, one_faced = 0, seen = 0;
  for (const BackgroundLeaf& l : model.leaves()) {
    if (l.normal.squaredNorm() == 0) continue;
    ++seen;
    if (l.instance == kWestId && l.instance_behind == kEastId) {
      ++two_faced;
      EXPECT_LT(l.normal.x(), 0) << "the normal faces the west room";
      EXPECT_EQ(l.color_bgr, kWestBgr);
      EXPECT_EQ(l.color_behind_bgr, kEastBgr);
      EXPECT_EQ(model.categories()[l.category], "wall");
      EXPECT_EQ(model.categories()[l.category_behind], "partition");
    } else if (l.instance == kEastId && l.instance_behind == kWestId) {
      ++two_faced;  // where the west views saw less of the wall
      EXPECT_GT(l.normal.x(), 0);
    } else if (l.instance_behind == 0) {
      ++one_faced;
      EXPECT_EQ(l.category_behind, 0);
      EXPECT_EQ(l.color_behind_bgr, l.color_bgr);
    }
  }
  EXPECT_GT(two_faced, seen / 2) << two_faced << " of " << seen;
  EXPECT_EQ(two_faced + one_faced, seen);

  // New poses on either side: each shows its own room's face, never the
  // other's (the wall's edges that one room never saw show no label).
  const BackgroundRenderer renderer(model);
  const Camera cam = TestCamera();
  BackgroundRender east, west, cast;
  renderer.Render(cam, LookPose(Eigen::Vector3d(3.2, 1.3, 1.3), M_PI - 0.1, 0),
                  &east);
  renderer.Render(cam, LookPose(Eigen::Vector3d(0.8, 1.7, 1.1), 0.1, 0), &west);
  // The reference ray cast agrees.
  RenderBackgroundByRayCast(model, cam,
                            LookPose(Eigen::Vector3d(3.2, 1.3, 1.3), M_PI, 0),
                            6.0, &cast);
  double own = 0, other = 0;
  Shares(east, kEastId, kEastBgr, kWestId, &own, &other);
  EXPECT_GT(own, 0.9);
  EXPECT_LT(other, 0.001);
  Shares(west, kWestId, kWestBgr, kEastId, &own, &other);
  EXPECT_GT(own, 0.9);
  EXPECT_LT(other, 0.001);
  Shares(cast, kEastId, kEastBgr, kWestId, &own, &other);
  EXPECT_GT(own, 0.9);
  EXPECT_LT(other, 0.001);
}

TEST(BackgroundFacesTest, BothFacesSurviveTheFiles) {
  const BackgroundModel model = BuildWall();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("rir_background_faces_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string bt = (dir / "background.bt").string();
  const std::string labels = (dir / "background_labels.bin").string();
  ASSERT_TRUE(model.Write(bt, labels).ok());
  StatusOr<BackgroundModel> back = LoadBackground(bt, labels);
  std::filesystem::remove_all(dir);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->leaves().size(), model.leaves().size());
  for (size_t i = 0; i < model.leaves().size(); ++i) {
    const BackgroundLeaf& a = model.leaves()[i];
    const BackgroundLeaf& b = back->leaves()[i];
    ASSERT_EQ(a.instance_behind, b.instance_behind);
    ASSERT_EQ(a.category_behind, b.category_behind);
    ASSERT_EQ(a.color_behind_bgr, b.color_behind_bgr);
    ASSERT_LT((a.normal - b.normal).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace rir
