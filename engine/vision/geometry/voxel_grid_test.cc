#include "engine/vision/geometry/voxel_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace rir {
namespace {

TEST(VoxelGridTest, KeysFollowFloorIncludingNegativeAndFaces) {
  VoxelGrid grid(0.1);
  VoxelKey k;
  ASSERT_TRUE(grid.KeyOf({0.05, -0.05, 0.25}, &k));
  EXPECT_EQ(k, (VoxelKey{0, -1, 2}));
  ASSERT_TRUE(grid.KeyOf({0.5, -0.5, -1e-9}, &k));  // 0.5 / 0.1 = 5 exactly
  EXPECT_EQ(k, (VoxelKey{5, -5, -1}));
  EXPECT_TRUE(
      grid.Center({0, -1, 2}).isApprox(Eigen::Vector3d(0.05, -0.05, 0.25)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(grid.KeyOf({nan, 0, 0}, &k));
  EXPECT_FALSE(grid.KeyOf({0, std::numeric_limits<double>::infinity(), 0}, &k));
  EXPECT_FALSE(grid.KeyOf({0, 0, 1e9}, &k));  // 1e10 voxels away
}

TEST(VoxelGridTest, CountsPointsPerVoxel) {
  VoxelGrid grid(0.5);
  // 3 points in voxel (0,0,0), 2 in (1,0,0), 1 in (-1,-1,-1), 1 ignored.
  const size_t ignored =
      grid.InsertPoints({{0.1, 0.1, 0.1},
                         {0.2, 0.4, 0.3},
                         {0.49, 0.0, 0.0},
                         {0.5, 0.1, 0.1},
                         {0.9, 0.4, 0.2},
                         {-0.1, -0.1, -0.1},
                         {std::numeric_limits<double>::quiet_NaN(), 0, 0}});
  EXPECT_EQ(ignored, 1u);
  EXPECT_EQ(grid.NumVoxels(), 3u);
  EXPECT_EQ(grid.PointCount({0.25, 0.25, 0.25}), 3);
  EXPECT_EQ(grid.PointCount({0.75, 0.25, 0.25}), 2);
  EXPECT_EQ(grid.PointCount({-0.25, -0.25, -0.25}), 1);
  EXPECT_EQ(grid.PointCount({5, 5, 5}), 0);
  EXPECT_EQ(grid.Find({7, 7, 7}), nullptr);
  EXPECT_EQ(grid.NumCovered(), 0u) << "points are not views";
}

TEST(VoxelGridTest, CoverageCountsEachViewOncePerVoxel) {
  VoxelGrid grid(1.0);
  // A view of voxels 0..9 along x, with many points in each voxel.
  std::vector<Eigen::Vector3d> view_a, view_b;
  for (int i = 0; i < 100; ++i) view_a.emplace_back(0.1 * i + 0.05, 0.5, 0.5);
  for (int i = 0; i < 100; ++i) view_b.emplace_back(0.1 * i + 5.05, 0.5, 0.5);
  EXPECT_EQ(grid.CountUncovered(view_a), 10u);
  EXPECT_EQ(grid.InsertView(view_a), 10u);
  // view_b covers voxels 5..14: 5 of them are new.
  EXPECT_EQ(grid.CountUncovered(view_b), 5u);
  EXPECT_EQ(grid.CountUncovered(view_b, 2), 10u);
  EXPECT_EQ(grid.InsertView(view_b), 5u);
  EXPECT_EQ(grid.NumCovered(), 15u);
  EXPECT_EQ(grid.NumCovered(2), 5u);
  EXPECT_EQ(grid.Find({7, 0, 0})->num_views, 2);
  EXPECT_EQ(grid.Find({2, 0, 0})->num_views, 1);
  EXPECT_EQ(grid.Find({2, 0, 0})->num_points, 0);
  EXPECT_EQ(grid.InsertView(view_a), 0u);
  EXPECT_EQ(grid.Find({2, 0, 0})->num_views, 2);
}

TEST(VoxelDownsampleTest, CentroidsAndMeanColours) {
  ColoredCloud cloud;
  cloud.points = {{0.01, 0.01, 0.01},
                  {0.03, 0.05, 0.07},
                  {0.15, 0.0, 0.0},
                  {-0.05, 0.0, 0.0}};
  cloud.colors_bgr = {{10, 20, 30}, {20, 40, 61}, {255, 0, 0}, {1, 2, 3}};
  StatusOr<ColoredCloud> down = VoxelDownsample(cloud, 0.1);
  ASSERT_TRUE(down.ok()) << down.status();
  ASSERT_EQ(down->points.size(), 3u);
  ASSERT_EQ(down->colors_bgr.size(), 3u);
  // Sorted by key: (-1,0,0), (0,0,0), (1,0,0).
  EXPECT_TRUE(down->points[0].isApprox(Eigen::Vector3d(-0.05, 0, 0)));
  EXPECT_TRUE(down->points[1].isApprox(Eigen::Vector3d(0.02, 0.03, 0.04)));
  EXPECT_EQ(down->colors_bgr[1], cv::Vec3b(15, 30, 46));  // 45.5 rounds up
  EXPECT_EQ(down->colors_bgr[2], cv::Vec3b(255, 0, 0));
}

TEST(VoxelDownsampleTest, DenseCloudKeepsOnePointPerVoxel) {
  ColoredCloud cloud;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j)
      cloud.points.emplace_back(0.025 * i, 0.025 * j, 1.0);
  cloud.points.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  size_t ignored = 0;
  StatusOr<ColoredCloud> down = VoxelDownsample(cloud, 0.1, &ignored);
  ASSERT_TRUE(down.ok());
  EXPECT_EQ(down->points.size(), 100u);  // 1 m x 1 m of 0.1 m voxels
  EXPECT_TRUE(down->colors_bgr.empty());
  EXPECT_EQ(ignored, 1u);
}

TEST(VoxelDownsampleTest, BadInput) {
  ColoredCloud cloud;
  cloud.points = {{0, 0, 0}, {1, 1, 1}};
  cloud.colors_bgr = {{1, 2, 3}};
  StatusOr<ColoredCloud> r = VoxelDownsample(cloud, 0.1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("2 points but 1 colours"),
            std::string::npos);
  cloud.colors_bgr.clear();
  EXPECT_FALSE(VoxelDownsample(cloud, 0.0).ok());
  EXPECT_FALSE(VoxelDownsample(cloud, -1.0).ok());
  EXPECT_FALSE(VoxelGrid::Create(std::nan("")).ok());
  EXPECT_TRUE(VoxelGrid::Create(0.05).ok());
}

}  // namespace
}  // namespace rir
