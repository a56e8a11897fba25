// LocateKnownObject on synthetic clusters with known motion: the motion is
// recovered from noisy keypoints with outliers, a twin that moved less
// wins a tie, an object whose keypoints are not in view is not found, and
// MoveObjectModel carries the clusters and the box.

#include "engine/vision/place/locate_object.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace rir {
namespace {

Rigid3d Pose(double x, double y, double z, double yaw_deg) {
  Rigid3d p;
  p.rotation = Eigen::Quaterniond(
      Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  p.translation = Eigen::Vector3d(x, y, z);
  return p;
}

// An object of `n` random points in a 20 cm cube with random descriptors
// (integers 0..255, as SIFT's), one cluster posed at `world_from_cluster`.
ObjectModel MakeObject(int32_t id, const Rigid3d& world_from_cluster, int n,
                       uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(-0.1f, 0.1f);
  std::uniform_int_distribution<int> byte(0, 255);
  ObjectModel m;
  m.id = id;
  m.category = "box";
  ObjectCluster c;
  c.world_from_cluster = world_from_cluster;
  c.descriptors.create(n, 128, CV_32F);
  for (int i = 0; i < n; ++i) {
    c.points.emplace_back(coord(rng), coord(rng), coord(rng));
    for (int k = 0; k < 128; ++k) {
      c.descriptors.at<float>(i, k) = static_cast<float>(byte(rng));
    }
  }
  m.clusters.push_back(c);
  m.box.world_from_object = world_from_cluster;
  m.box.size_m = Eigen::Vector3d(0.2, 0.2, 0.2);
  return m;
}

// The view's features of `model`'s cluster after `motion`, seen by a camera
// at `world_from_camera`: every point with 2 mm noise and its descriptor
// perturbed by +-3, plus `outliers` random keypoints, all at pixel (5, 5).
LiftedFeatures View(const ObjectModel& model, const Rigid3d& motion,
                    const Rigid3d& world_from_camera, int outliers) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::uniform_int_distribution<int> jitter(-3, 3), byte(0, 255);
  const ObjectCluster& c = model.clusters[0];
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  LiftedFeatures f;
  const int n = c.num_points();
  f.descriptors.create(n + outliers, 128, CV_8U);
  for (int i = 0; i < n + outliers; ++i) {
    Eigen::Vector3d world;
    if (i < n) {
      world = motion * (c.world_from_cluster *
                        c.points[static_cast<size_t>(i)].cast<double>());
      world += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    } else {
      world = world_from_camera * Eigen::Vector3d(0.3 * (i % 5), 0.1, 1.5);
    }
    f.points_camera.push_back(camera_from_world * world);
    f.keypoints.emplace_back(5.0f, 5.0f, 3.0f);
    for (int k = 0; k < 128; ++k) {
      const int v =
          i < n ? static_cast<int>(c.descriptors.at<float>(i, k)) + jitter(rng)
                : byte(rng);
      f.descriptors.at<uint8_t>(i, k) =
          static_cast<uint8_t>(std::clamp(v, 0, 255));
    }
  }
  return f;
}

TEST(LocateKnownObject, RecoversTheMotionOfAMovedObject) {
  ObjectLibrary library;
  library.objects.push_back(MakeObject(3, Pose(1.0, 2.0, 0.5, 10), 80, 1));
  // 25 cm along x, 15 cm back along y, turned 30 degrees about itself.
  const Rigid3d motion = Pose(1.25, 1.85, 0.5, 30) * Pose(-1.0, -2.0, -0.5, 0);
  const Rigid3d camera = Pose(0.0, 0.0, 1.0, -20);
  const LiftedFeatures f = View(library.objects[0], motion, camera, 40);
  const cv::Mat mask = cv::Mat::ones(20, 20, CV_8UC1);
  const std::optional<ObjectSighting> s =
      LocateKnownObject(library, {3}, f, mask, camera);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->id, 3);
  EXPECT_GE(s->inliers, 70);
  const Rigid3d box_now = motion * library.objects[0].box.world_from_object;
  const Rigid3d got =
      s->now_from_training * library.objects[0].box.world_from_object;
  EXPECT_LT((got.translation - box_now.translation).norm(), 0.005);
  EXPECT_LT(RotationDistanceDeg(got, box_now), 1.0);
  EXPECT_NEAR(s->moved_m,
              (box_now.translation -
               library.objects[0].box.world_from_object.translation)
                  .norm(),
              0.005);

  // Outside the mask there is nothing to find.
  EXPECT_FALSE(LocateKnownObject(library, {3}, f,
                                 cv::Mat::zeros(20, 20, CV_8UC1), camera)
                   .has_value());
  // Another object's descriptors do not align.
  library.objects.push_back(MakeObject(4, Pose(1.0, 2.0, 0.5, 10), 80, 2));
  EXPECT_FALSE(LocateKnownObject(library, {4}, f, mask, camera).has_value());

  ObjectModel moved = library.objects[0];
  MoveObjectModel(s->now_from_training, &moved);
  EXPECT_LT(
      (moved.box.world_from_object.translation - box_now.translation).norm(),
      0.005);
  EXPECT_LT(RotationDistanceDeg(
                moved.clusters[0].world_from_cluster,
                motion * library.objects[0].clusters[0].world_from_cluster),
            1.0);
}

TEST(LocateKnownObject, OfTwoTwinsTheOneThatMovedLessWins) {
  // Two identical objects (same points and descriptors) 1.2 m apart; the
  // view shows one of them 5 cm from where the first stood.
  ObjectLibrary library;
  library.objects.push_back(MakeObject(5, Pose(1.0, 1.0, 0.4, 0), 60, 9));
  library.objects.push_back(MakeObject(6, Pose(2.2, 1.0, 0.4, 0), 60, 9));
  library.objects[0].look_alikes = {6};
  library.objects[1].look_alikes = {5};
  const Rigid3d motion = Pose(0.05, 0.0, 0.0, 0);
  const Rigid3d camera = Pose(0.0, 0.0, 1.0, 0);
  const LiftedFeatures f = View(library.objects[0], motion, camera, 10);
  const cv::Mat mask = cv::Mat::ones(20, 20, CV_8UC1);
  for (const std::vector<int32_t>& order :
       {std::vector<int32_t>{5, 6}, std::vector<int32_t>{6, 5}}) {
    const std::optional<ObjectSighting> s =
        LocateKnownObject(library, order, f, mask, camera);
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->id, 5);
    EXPECT_NEAR(s->moved_m, 0.05, 0.005);
  }
  // Without the near twin among the candidates, the far one is found, and
  // it moved by 1.15 m.
  const std::optional<ObjectSighting> far =
      LocateKnownObject(library, {6}, f, mask, camera);
  ASSERT_TRUE(far.has_value());
  EXPECT_NEAR(far->moved_m, 1.15, 0.005);
}

}  // namespace
}  // namespace rir
